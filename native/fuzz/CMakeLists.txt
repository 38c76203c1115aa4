# libFuzzer targets, one per reader (UOS_FUZZ=ON, clang; scripts/fuzz.sh builds and runs them
# into ${CMAKE_BINARY_DIR}/bin/fuzz). The library is built with -fsanitize=fuzzer-no-link
# (coverage) and the sanitizers; these executables link libFuzzer's main.
set(UOS_FUZZ_TARGETS fuzz_sphere_ply fuzz_mesh_off fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_stl
  fuzz_point_cloud_ply fuzz_vdb)
foreach(t ${UOS_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE uos_core)
  uos_sanitize(${t})
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/fuzz
    BUILD_WITH_INSTALL_RPATH TRUE INSTALL_RPATH "$ORIGIN/../../lib")
endforeach()

# Writes the .vdb seeds of fuzz_vdb (scripts/fuzz_seeds.py).
add_executable(make_vdb_seeds make_vdb_seeds.cpp)
target_link_libraries(make_vdb_seeds PRIVATE uos_core)
uos_sanitize(make_vdb_seeds)
set_target_properties(make_vdb_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/fuzz
  BUILD_WITH_INSTALL_RPATH TRUE INSTALL_RPATH "$ORIGIN/../../lib")
