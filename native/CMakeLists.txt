find_package(CGAL REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)          # glTF, FBX, COLLADA, 3DS meshes
find_package(urdfdom REQUIRED)         # robots (URDF)
find_package(yaml-cpp REQUIRED)        # cuRobo's sphere YAML
find_package(nlohmann_json REQUIRED)   # sphere-set JSON

# The core library: every computation lives here (no Python, no Blender).
# Grouped by stage (src/<stage>/, headers in include/uos/<stage>/, pipeline steps in
# include/uos/<stage>/internal/); the sources' own headers sit beside them.
file(GLOB_RECURSE UOS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(uos_core SHARED ${UOS_SOURCES})
set_target_properties(uos_core PROPERTIES OUTPUT_NAME uos LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(uos_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(uos_core PUBLIC Eigen3::Eigen OpenVDB::openvdb CGAL::CGAL TBB::tbb TBB::tbbmalloc)
target_link_libraries(uos_core PRIVATE assimp::assimp urdfdom::urdfdom_model yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(uos_core PUBLIC CGAL_LINKED_WITH_TBB)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/core/version.cpp PROPERTIES
  COMPILE_DEFINITIONS UOS_VERSION="${PROJECT_VERSION}")  # the one place the version is written
target_compile_options(uos_core PRIVATE -Wall -Wextra -Wno-deprecated-declarations)
uos_sanitize(uos_core)

# The command-line tool.
add_executable(uos cli/main.cpp cli/match_commands.cpp cli/mesh_command.cpp cli/batch_command.cpp cli/robot_command.cpp)
target_link_libraries(uos PRIVATE uos_core CLI11::CLI11)
set_target_properties(uos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  BUILD_WITH_INSTALL_RPATH TRUE INSTALL_RPATH "$ORIGIN/../lib")
uos_sanitize(uos)
if(UOS_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Python module, for /usr/bin/python3 (the interpreter Blender 3.4 embeds).
if(UOS_BUILD_PYTHON)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND NOT DEFINED Python_EXECUTABLE)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 REQUIRED CONFIG)
  pybind11_add_module(uos_python MODULE python/uos_module.cpp python/bind_core.cpp python/bind_io.cpp
    python/bind_surface.cpp python/bind_measure.cpp python/bind_simplify.cpp python/bind_convert.cpp
    python/bind_match.cpp)  # one binding file per stage
  set_target_properties(uos_python PROPERTIES OUTPUT_NAME uos
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
    BUILD_WITH_INSTALL_RPATH TRUE INSTALL_RPATH "$ORIGIN:$ORIGIN/../lib")
  target_link_libraries(uos_python PRIVATE uos_core)
  add_custom_command(TARGET uos_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/python/uos.pyi ${CMAKE_BINARY_DIR}/python/uos.pyi)
  # The batch runner (uos batch, python3 -m uos_batch) is pure Python, beside the module; copied
  # whenever it changes (a POST_BUILD copy would wait for the module to relink).
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/uos_batch.py
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/python/uos_batch.py ${CMAKE_BINARY_DIR}/python/uos_batch.py
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/uos_batch.py)
  add_custom_target(uos_batch_py DEPENDS ${CMAKE_BINARY_DIR}/python/uos_batch.py)
  add_dependencies(uos_python uos_batch_py)
  add_dependencies(uos uos_batch_py)
endif()

if(TARGET uos_python AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # The installable packages (scripts/make_wheel.py): build/dist/uos-*.whl (the module with
  # every library it needs beyond glibc and libstdc++, vendored with $ORIGIN run paths), the
  # Blender 4.2+ extension build/union_of_spheres-<version>.zip (its manifest lists the wheel)
  # and the Blender 3.x add-on build/union_of_spheres.zip (the same files in its lib/).
  add_custom_target(uos_packages ALL
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_wheel.py ${CMAKE_BINARY_DIR}
    DEPENDS uos_python uos_core
    COMMENT "Packaging the uos wheel, the Blender extension and the Blender 3.x add-on")
endif()
