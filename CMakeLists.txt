cmake_minimum_required(VERSION 3.16...3.25)
project(usvt VERSION 0.1.0 DESCRIPTION "Radar-camera perception pipeline for unmanned surface vehicles"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

find_program(USVT_CCACHE ccache)
if(USVT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${USVT_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${USVT_CCACHE}")
endif()

include(UsvtCompileOptions)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn video calib3d features2d)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)

if(USVT_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
endif()
if(USVT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where tests find deploy/ configs and shared fixtures.
set(USVT_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
if(USVT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
