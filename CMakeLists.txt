cmake_minimum_required(VERSION 3.25)
project(fss VERSION 0.2.0 DESCRIPTION "Fuzzy soft shadows for augmented reality" LANGUAGES C CXX)

# Targets and walls (docs/architecture.md): every arrow points down, never from core to a tool.
#   fss::core     scene, preparation, lights, shadow maps, techniques, fuzzy, receivers,
#                 shading, renderer, GL context: what rendering needs and nothing more
#   fss::outputs  output files by extension (PNG 8/16-bit, EXR), progress bars   -> core
#   fss::ar       tracking, pose, video, lights from HDR panoramas               -> outputs, core
#   fss::tools    Embree reference, evaluation, fitting, benchmark models, plots -> ar, outputs, core
#   fss           the command line: parses arguments and calls the above
# Works as the top-level project, through add_subdirectory (paths from
# CMAKE_CURRENT_SOURCE_DIR) and installed, through find_package(fss COMPONENTS ...).

set(FSS_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(FSS_TOP_LEVEL ON)
endif()

option(FSS_BUILD_SHARED "Build the fss libraries as shared libraries" OFF)
option(FSS_BUILD_CLI "Build the fss command-line tool and the viewer" ON)
option(FSS_BUILD_TESTS "Build the GoogleTest suite" ${FSS_TOP_LEVEL})
option(FSS_BUILD_BENCH "Build the Google Benchmark programs" ${FSS_TOP_LEVEL})
option(FSS_INSTALL "Generate the install rules" ${FSS_TOP_LEVEL})
option(FSS_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; cmake --preset fuzz)" OFF)

if(FSS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo)
  endif()
endif()
if(FSS_BUILD_SHARED)
  set(FSS_LIBRARY_TYPE SHARED)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
else()
  set(FSS_LIBRARY_TYPE STATIC)
endif()

include(GNUInstallDirs)
set(FSS_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(FSS_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The shipped fuzzy systems, where an installed fss finds them (fss fis, docs).
set(FSS_INSTALL_FISDIR ${CMAKE_INSTALL_DATADIR}/fss/fis)

find_package(PkgConfig REQUIRED)
# Core dependencies (also listed in cmake/fssConfig.cmake.in for consumers).
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET fuzzylite)
pkg_check_modules(QHULL REQUIRED IMPORTED_TARGET qhull_r)
find_package(tomlplusplus REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glm REQUIRED)
find_package(assimp REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
find_package(meshoptimizer REQUIRED)
# Outputs, AR and tools.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(embree 3 REQUIRED)
find_package(NLopt REQUIRED)

configure_file(${FSS_ROOT}/cmake/version.h.in ${FSS_GENERATED}/include/fss/version.h @ONLY)

# GLSL sources live beside the C++ of their stage (src/<stage>/*.glsl) and are compiled into
# the core as strings, so the library needs no files at run time.
file(GLOB_RECURSE FSS_SHADERS CONFIGURE_DEPENDS ${FSS_ROOT}/src/*.glsl ${FSS_ROOT}/src/*.vert
     ${FSS_ROOT}/src/*.frag ${FSS_ROOT}/src/*.geom ${FSS_ROOT}/src/*.comp)
set(FSS_EMBEDDED ${FSS_SHADERS} ${FSS_ROOT}/fis/paper.fll ${FSS_ROOT}/fis/paper-minmax.fll
    ${FSS_ROOT}/fis/fitted.fll ${FSS_ROOT}/fis/smooth-visibility.fll ${FSS_ROOT}/fis/smooth-16.fll
    ${FSS_ROOT}/fis/smooth-4.fll)
string(REPLACE ";" "|" FSS_EMBEDDED_ARG "${FSS_EMBEDDED}")
set(FSS_EMBED_CPP ${FSS_GENERATED}/embedded.cpp)
add_custom_command(
  OUTPUT ${FSS_EMBED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${FSS_EMBED_CPP} -DROOT=${FSS_ROOT}
          "-DFILES=${FSS_EMBEDDED_ARG}" -P ${FSS_ROOT}/cmake/embed.cmake
  DEPENDS ${FSS_EMBEDDED} ${FSS_ROOT}/cmake/embed.cmake
  COMMENT "Embedding shaders and the shipped fuzzy systems" VERBATIM)

# fss_add_library(NAME component SOURCES... DIRS stage folders)
function(fss_add_library target component)
  cmake_parse_arguments(A "" "" "DIRS;EXTRA" ${ARGN})
  set(sources ${A_EXTRA})
  foreach(d IN LISTS A_DIRS)
    file(GLOB s CONFIGURE_DEPENDS ${FSS_ROOT}/src/${d}/*.cpp)
    list(APPEND sources ${s})
  endforeach()
  add_library(${target} ${FSS_LIBRARY_TYPE} ${sources})
  add_library(fss::${component} ALIAS ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${target} EXPORT_NAME ${component}
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${FSS_ROOT}/include> $<BUILD_INTERFACE:${FSS_GENERATED}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${FSS_ROOT}/src)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()

fss_add_library(fss_core core
  DIRS scene receivers lights shadowmaps visibility fuzzy techniques shading io gl
  EXTRA ${FSS_EMBED_CPP})
target_include_directories(fss_core PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(fss_core
  PUBLIC glm::glm
  PRIVATE PkgConfig::EPOXY PkgConfig::FUZZYLITE tomlplusplus::tomlplusplus OpenGL::EGL
          assimp::assimp TBB::tbb spdlog::spdlog fmt::fmt Threads::Threads JPEG::JPEG PNG::PNG
          meshoptimizer::meshoptimizer PkgConfig::QHULL)

fss_add_library(fss_outputs outputs DIRS outputs)
target_link_libraries(fss_outputs PUBLIC fss_core PRIVATE opencv_core opencv_imgcodecs fmt::fmt)

fss_add_library(fss_ar ar DIRS ar environment)
target_link_libraries(fss_ar
  PUBLIC fss_core fss_outputs
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d
          opencv_aruco spdlog::spdlog fmt::fmt)

fss_add_library(fss_tools tools DIRS reference eval fit bench tools)
target_link_libraries(fss_tools
  PUBLIC fss_core fss_outputs fss_ar
  PRIVATE PkgConfig::EPOXY PkgConfig::FUZZYLITE opencv_core opencv_imgproc opencv_imgcodecs
          embree meshoptimizer::meshoptimizer NLopt::nlopt TBB::tbb spdlog::spdlog fmt::fmt)

set(FSS_LIBRARIES fss_core fss_outputs fss_ar fss_tools)

if(FSS_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  # fss live: a GLFW window with a Dear ImGui panel (Debian's libimgui-dev ships the GLFW and
  # OpenGL 3 backends in its static library).
  find_package(glfw3 REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  file(GLOB FSS_CLI_SOURCES CONFIGURE_DEPENDS ${FSS_ROOT}/src/cli/*.cpp ${FSS_ROOT}/src/live/*.cpp)
  add_executable(fss ${FSS_CLI_SOURCES})
  target_include_directories(fss PRIVATE ${FSS_ROOT}/src)
  target_compile_options(fss PRIVATE -Wall -Wextra)
  target_link_libraries(fss PRIVATE fss_tools fss_ar fss_outputs fss_core CLI11::CLI11
                        spdlog::spdlog fmt::fmt PkgConfig::IMGUI glfw PkgConfig::EPOXY
                        opencv_core opencv_imgproc opencv_videoio opencv_calib3d ${CMAKE_DL_LIBS})
  target_compile_definitions(fss PRIVATE FSS_SOURCE_DIR="${FSS_ROOT}")
  if(FSS_BUILD_SHARED)
    set_target_properties(fss PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  endif()

  # An interactive example: the core inside an ordinary GLFW window's context.
  add_executable(fss_viewer ${FSS_ROOT}/examples/viewer.cpp)
  target_link_libraries(fss_viewer PRIVATE fss_core glfw)
endif()

if(FSS_INSTALL)
  include(CMakePackageConfigHelpers)
  set(FSS_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/fss)
  install(DIRECTORY ${FSS_ROOT}/include/fss ${FSS_GENERATED}/include/fss
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${FSS_ROOT}/fis/paper.fll ${FSS_ROOT}/fis/paper-minmax.fll
                ${FSS_ROOT}/fis/fitted.fll ${FSS_ROOT}/fis/smooth-visibility.fll
                ${FSS_ROOT}/fis/smooth-16.fll ${FSS_ROOT}/fis/smooth-4.fll
          DESTINATION ${FSS_INSTALL_FISDIR})
  foreach(lib IN LISTS FSS_LIBRARIES)
    get_target_property(component ${lib} EXPORT_NAME)
    install(TARGETS ${lib} EXPORT fss-${component}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(EXPORT fss-${component} NAMESPACE fss:: FILE fss-${component}-targets.cmake
            DESTINATION ${FSS_CMAKEDIR})
  endforeach()
  if(FSS_BUILD_CLI)
    install(TARGETS fss RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  configure_package_config_file(${FSS_ROOT}/cmake/fssConfig.cmake.in
    ${FSS_GENERATED}/fssConfig.cmake INSTALL_DESTINATION ${FSS_CMAKEDIR})
  write_basic_package_version_file(${FSS_GENERATED}/fssConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${FSS_GENERATED}/fssConfig.cmake ${FSS_GENERATED}/fssConfigVersion.cmake
          DESTINATION ${FSS_CMAKEDIR})
  # pkg-config for the core (static: its private dependencies go in Requires.private).
  file(RELATIVE_PATH FSS_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  configure_file(${FSS_ROOT}/cmake/fss-core.pc.in ${FSS_GENERATED}/fss-core.pc @ONLY)
  install(FILES ${FSS_GENERATED}/fss-core.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

if(FSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FSS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FSS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
