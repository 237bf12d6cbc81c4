# libFuzzer targets (clang only; docs/reliability.md). The whole build uses the "fuzz" preset,
# which instruments every fss library with -fsanitize=fuzzer-no-link,address,undefined; each
# target here adds libFuzzer's driver. Run them with scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FSS_BUILD_FUZZ needs clang (cmake --preset fuzz)")
endif()
set(FSS_FUZZ_TARGETS scene fis mesh calibration image panorama)
foreach(t IN LISTS FSS_FUZZ_TARGETS)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE fss_ar fss_core opencv_core opencv_imgcodecs)
  target_include_directories(fuzz_${t} PRIVATE ${FSS_ROOT}/src)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE opencv_core opencv_imgcodecs)
