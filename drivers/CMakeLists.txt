# vimu_drivers: Linux links (SocketCAN, serial, candump logs, GPIO). Depends on
# vimu_protocol and the OS.
add_library(vimu_drivers STATIC
  src/candump_log.cpp
  src/candump_writer.cpp
  src/realtime.cpp
  src/serial/serial_link.cpp
  src/socketcan/socketcan_link.cpp)
add_library(vimu::drivers ALIAS vimu_drivers)
target_include_directories(vimu_drivers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vimu_drivers PUBLIC vimu_protocol PRIVATE $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_drivers PROPERTIES EXPORT_NAME drivers POSITION_INDEPENDENT_CODE ON)
