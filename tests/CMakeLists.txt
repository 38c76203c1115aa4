find_package(GTest REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB_RECURSE UOS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/test_*.cpp)  # cpp/<stage>/
add_executable(uos_tests ${UOS_TEST_SOURCES})
# The robot tests parse what the library writes with the libraries planners use.
target_link_libraries(uos_tests PRIVATE uos_core GTest::gtest GTest::gtest_main urdfdom::urdfdom_model yaml-cpp
  nlohmann_json::nlohmann_json)
# White-box tests of internal steps (convert/test_conservative_fit.cpp) include native/src
# headers; the shared helpers (test_support.h, ...) sit in cpp/ above the stage folders.
target_include_directories(uos_tests PRIVATE ${PROJECT_SOURCE_DIR}/native/src ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_compile_definitions(uos_tests PRIVATE UOS_CGAL_DATA_TARBALL="/usr/share/doc/libcgal-dev/data.tar.gz")
# Only the version test needs the project's version (other sources keep their compile lines).
set_source_files_properties(cpp/core/test_version.cpp PROPERTIES COMPILE_DEFINITIONS UOS_PROJECT_VERSION="${PROJECT_VERSION}")
set_target_properties(uos_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
uos_sanitize(uos_tests)
include(GoogleTest)
# One CTest test per GoogleTest test, except the suites whose tests share fits made once per
# process (the test robot's links; the hand's fits; the hand and knot at 100, 200 and 170
# spheres), which separate processes would each repeat. Each of those runs as one test, with a
# cost so that a parallel ctest starts them first instead of running one alone at the end
# (without a cost, as on a fresh build, tests start in the order they are declared).
set(UOS_SHARED_FIT_SUITES RobotSpheres FitSpheres ShapeDistance SphereMatching)
# Their tests that share no fit run on their own (the sanitizer subset picks them by name).
set(UOS_SHARED_FIT_ALONE FitSpheres.BadInputIsAnError SphereMatching.RejectsBadInput)
list(TRANSFORM UOS_SHARED_FIT_SUITES APPEND ".*" OUTPUT_VARIABLE UOS_SHARED_FIT_FILTERS)
list(JOIN UOS_SHARED_FIT_FILTERS ":" UOS_SHARED_FIT_FILTER)
list(JOIN UOS_SHARED_FIT_ALONE ":" UOS_SHARED_FIT_ALONE_FILTER)
gtest_discover_tests(uos_tests TEST_FILTER "-${UOS_SHARED_FIT_FILTER}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
set(cost 1000)
foreach(suite IN LISTS UOS_SHARED_FIT_SUITES)
  add_test(NAME ${suite}.All COMMAND uos_tests --gtest_filter=${suite}.*-${UOS_SHARED_FIT_ALONE_FILTER})
  set_tests_properties(${suite}.All PROPERTIES TIMEOUT 600 COST ${cost})
  math(EXPR cost "${cost} - 100")
endforeach()
foreach(test IN LISTS UOS_SHARED_FIT_ALONE)
  add_test(NAME ${test} COMMAND uos_tests --gtest_filter=${test})
  set_tests_properties(${test} PROPERTIES TIMEOUT 600)
endforeach()
