# vimu_firmware: the emulated IMU. Depends on vimu_protocol only. Built with the embedded
# guard (no float registers, no exceptions, no RTTI); tests/ check it has no heap symbols.
add_library(vimu_firmware STATIC
  src/errors/error_model.cpp
  src/imu_emulator.cpp
  src/math/gaussian.cpp
  src/motion/course_trajectory.cpp
  src/motion/static_motion.cpp
  src/profiles.cpp)
add_library(vimu::firmware ALIAS vimu_firmware)
target_include_directories(vimu_firmware PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vimu_firmware PUBLIC vimu_protocol PRIVATE $<BUILD_INTERFACE:vimu_warnings>)
vimu_embedded_target(vimu_firmware)
set_target_properties(vimu_firmware PROPERTIES EXPORT_NAME firmware POSITION_INDEPENDENT_CODE ON)
