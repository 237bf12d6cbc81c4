find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB FSS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fss_tests ${FSS_TEST_SOURCES})
target_include_directories(fss_tests PRIVATE ${FSS_ROOT}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fss_tests PRIVATE fss_tools fss_ar fss_outputs fss_core GTest::gtest
                      GTest::gtest_main ${OpenCV_LIBS} tomlplusplus::tomlplusplus
                      PkgConfig::FUZZYLITE PkgConfig::EPOXY TBB::tbb fmt::fmt)
target_compile_definitions(fss_tests PRIVATE
  FSS_SOURCE_DIR="${FSS_ROOT}" FSS_BINARY_DIR="${PROJECT_BINARY_DIR}" FSS_CLI="$<TARGET_FILE:fss>")
# Every test renders headless on whatever EGL gives (llvmpipe on a machine without a GPU).
gtest_discover_tests(fss_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The sanitizer run preloads a dlclose that keeps libraries mapped, so that leaks in drivers
# unloaded at exit can be named (tests/sanitizers/keep_loaded.c); built without sanitizers.
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_library(fss_keep_loaded SHARED ${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/keep_loaded.c)
  set_target_properties(fss_keep_loaded PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_compile_options(fss_keep_loaded PRIVATE -fno-sanitize=all)
  target_link_options(fss_keep_loaded PRIVATE -fno-sanitize=all)
  add_dependencies(fss_tests fss_keep_loaded)
endif()
