# A program outside fss that uses it the way an integrator would: only find_package(fss) and
# the public headers (or, with -DFSS_CONSUMER_SOURCE=<fss checkout>, add_subdirectory).
#
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build/consumer && build/consumer/fss_consumer scene.toml out.png
cmake_minimum_required(VERSION 3.25)
project(fss_consumer LANGUAGES CXX)

set(FSS_CONSUMER_SOURCE "" CACHE PATH "An fss source tree to build with add_subdirectory instead of find_package")
if(FSS_CONSUMER_SOURCE)
  add_subdirectory(${FSS_CONSUMER_SOURCE} fss EXCLUDE_FROM_ALL)
else()
  find_package(fss 0.2 REQUIRED COMPONENTS core)
endif()

add_executable(fss_consumer main.cpp)
# Only the core: no OpenCV, Embree or NLopt reaches this program.
target_link_libraries(fss_consumer PRIVATE fss::core)
