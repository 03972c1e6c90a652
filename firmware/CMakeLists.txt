# vimu_firmware: the emulated IMU. Depends on vimu_protocol only. Built with the embedded
# guard (no float registers, no exceptions, no RTTI); tests/ check it has no heap symbols.
set(VIMU_FIRMWARE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/errors/error_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/imu_emulator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/math/gaussian.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/math/wide_integer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion/course_trajectory.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion/static_motion.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/profiles.cpp)
# The Cortex-M image's build (boards/mps2_an386), also the portable x86 build that checks it:
# every built-in profile needs 9 random streams per sensor; 12 leave room for a bias-instability
# term on each axis, and up to two such terms per axis are held (RAM). It sends CAN FD frames in
# COBS packets and no truth: no classic CAN framing, no truth pose (2 KB of flash;
# include/vimu/firmware/build_options.hpp).
set(VIMU_MCU_BUILD_OPTIONS VIMU_FIRMWARE_STREAM_POOL=12 VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS=2
    VIMU_FIRMWARE_CLASSIC_CAN=0 VIMU_FIRMWARE_TRUTH_POSE=0)

function(vimu_add_firmware target)
  add_library(${target} STATIC ${VIMU_FIRMWARE_SOURCES})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_FUNCTION_LIST_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC vimu_protocol PRIVATE $<BUILD_INTERFACE:vimu_warnings>)
  vimu_embedded_target(${target})
  # The compile-time tables (ziggurat, sine) take more constexpr steps than the compilers'
  # defaults: GCC's 2^25 under UBSan with the portable 128-bit type, Clang's 2^20 always.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -fconstexpr-ops-limit=1073741824)
  elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${target} PRIVATE -fconstexpr-steps=1073741824)
  endif()
endfunction()

vimu_add_firmware(vimu_firmware)
add_library(vimu::firmware ALIAS vimu_firmware)
set_target_properties(vimu_firmware PROPERTIES EXPORT_NAME firmware)
if(NOT VIMU_MCU)  # shared consumers on the PC; a bare-metal image is linked at fixed addresses
  set_target_properties(vimu_firmware PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
if(VIMU_MCU)
  target_compile_definitions(vimu_firmware PUBLIC ${VIMU_MCU_BUILD_OPTIONS})
elseif(VIMU_BUILD_TESTS)
  # The MCU's arithmetic and pool on x86 (boards/native_sim), compared with the native build.
  vimu_add_firmware(vimu_firmware_portable)
  target_compile_definitions(vimu_firmware_portable PUBLIC VIMU_PORTABLE_INT128 ${VIMU_MCU_BUILD_OPTIONS})
endif()
