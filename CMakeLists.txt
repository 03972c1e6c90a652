cmake_minimum_required(VERSION 3.25)
project(vimu VERSION 0.1.0 LANGUAGES CXX)

# vimu: a virtual IMU. Layering (enforced below by vimu_check_layering):
#   protocol <- firmware;  protocol <- drivers;  protocol, Eigen <- host;  all <- tools.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VIMU_BUILD_TESTS "Build the unit and integration tests" ON)
option(VIMU_BUILD_TOOLS "Build the vimu program" ON)
option(VIMU_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(VIMU_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(VIMU_PCH "Precompile Eigen for the host library (a tools PCH measured slower: docs/testing.md)" ON)

# A bare-metal toolchain (cmake/toolchains/arm-none-eabi-cortex-m4.cmake, preset mcu-cortex-m4)
# builds the embedded layers and the microcontroller board only.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(VIMU_MCU ON)
  # Link-time optimization: the image is one program, so code shared across files (the fixed
  # point's templates, the protocol's encoders) is laid out once (1.8 KB of flash less).
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
else()
  set(VIMU_MCU OFF)
endif()

include(GNUInstallDirs)
include(cmake/VimuWarnings.cmake)
include(cmake/VimuEmbedded.cmake)
include(cmake/VimuLayering.cmake)

add_subdirectory(protocol)
add_subdirectory(firmware)
add_subdirectory(boards/common)
if(VIMU_MCU)
  add_subdirectory(boards/mps2_an386)
  return()
endif()
add_subdirectory(boards/native_sim)
add_subdirectory(drivers)
add_subdirectory(boards/linux)
add_subdirectory(host)
if(VIMU_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

vimu_check_layering()

if(VIMU_BUILD_TESTS OR VIMU_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/VimuInstall.cmake)
