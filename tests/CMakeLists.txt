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
set_target_properties(uos_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
uos_sanitize(uos_tests)
include(GoogleTest)
# One CTest test per GoogleTest test, except the robot's: they share one fit of the test robot
# (about 30 s), which separate processes would each repeat, so they run as one.
gtest_discover_tests(uos_tests TEST_FILTER "-RobotSpheres.*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
add_test(NAME RobotSpheres.All COMMAND uos_tests --gtest_filter=RobotSpheres.*)
# The longest test, and the last one declared: its cost makes a parallel ctest start it first
# rather than run it alone at the end (without a cost, as on a fresh build, tests start in order).
set_tests_properties(RobotSpheres.All PROPERTIES TIMEOUT 600 COST 1000)
