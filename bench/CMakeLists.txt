find_package(benchmark REQUIRED)
# CPU micro-benchmarks of the model builder; the frame-time benchmark is `fss bench`.
add_executable(fss_microbench ${CMAKE_CURRENT_SOURCE_DIR}/bench_models.cpp)
target_link_libraries(fss_microbench PRIVATE fss_tools benchmark::benchmark_main)
target_include_directories(fss_microbench PRIVATE ${FSS_ROOT}/src)
