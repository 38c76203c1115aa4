find_package(GTest REQUIRED)
file(GLOB UOS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/test_*.cpp)
add_executable(uos_tests ${UOS_TEST_SOURCES})
target_link_libraries(uos_tests PRIVATE uos_core GTest::gtest GTest::gtest_main)
target_compile_definitions(uos_tests PRIVATE UOS_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data"
  UOS_CGAL_DATA_TARBALL="/usr/share/doc/libcgal-dev/data.tar.gz")
set_target_properties(uos_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(GoogleTest)
gtest_discover_tests(uos_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
