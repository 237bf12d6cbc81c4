find_package(benchmark REQUIRED)
# CPU micro-benchmarks of the model builder; the frame-time benchmark is `fss bench`.
add_executable(fss_microbench ${CMAKE_CURRENT_SOURCE_DIR}/bench_models.cpp)
target_link_libraries(fss_microbench PRIVATE fss_tools benchmark::benchmark_main)
target_include_directories(fss_microbench PRIVATE ${FSS_ROOT}/src)

# The floor of the main pass (docs/benchmarks.md): a camera pass that only reads the n maps,
# timed beside fss's main pass in the same scene. Uses the core's internals (src/).
add_executable(fss_minimal_pass ${CMAKE_CURRENT_SOURCE_DIR}/minimal_pass.cpp)
target_link_libraries(fss_minimal_pass PRIVATE fss_tools fss_ar fss_outputs fss_core PkgConfig::EPOXY)
target_include_directories(fss_minimal_pass PRIVATE ${FSS_ROOT}/src)
