# vimu_drivers: Linux links (SocketCAN, serial, candump logs, GPIO). Depends on
# vimu_protocol and the OS.
add_library(vimu_drivers STATIC
  src/candump_log.cpp
  src/candump_writer.cpp
  src/frame_source.cpp
  src/gpio/gpiod_lines.cpp
  src/gpio/sync_signals.cpp
  src/link_spec.cpp
  src/realtime.cpp
  src/text_file.cpp
  src/serial/serial_link.cpp
  src/socketcan/socketcan_link.cpp)
add_library(vimu::drivers ALIAS vimu_drivers)
target_include_directories(vimu_drivers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# libgpiod 1.6 (Debian 12) or 2.x: the API differs, chosen by the version pkg-config reports.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
if(GPIOD_VERSION VERSION_GREATER_EQUAL 2)
  set(VIMU_LIBGPIOD_V2 1 CACHE INTERNAL "libgpiod 2.x API")
else()
  set(VIMU_LIBGPIOD_V2 0 CACHE INTERNAL "libgpiod 2.x API")
endif()
message(STATUS "vimu: libgpiod ${GPIOD_VERSION} (VIMU_LIBGPIOD_V2=${VIMU_LIBGPIOD_V2})")
set_source_files_properties(src/gpio/gpiod_lines.cpp PROPERTIES COMPILE_DEFINITIONS VIMU_LIBGPIOD_V2=${VIMU_LIBGPIOD_V2})
target_link_libraries(vimu_drivers PUBLIC vimu_protocol PRIVATE PkgConfig::GPIOD $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_drivers PROPERTIES EXPORT_NAME drivers POSITION_INDEPENDENT_CODE ON)

# vimu_drivers_http: the host's HTTP endpoint (Debian's cpp-httplib). A target of its own so
# that vimu::drivers does not need cpp-httplib; used by the vimu program, not installed.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
add_library(vimu_drivers_http STATIC http/metrics_server.cpp)
target_include_directories(vimu_drivers_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/http/include)
target_link_libraries(vimu_drivers_http PRIVATE PkgConfig::HTTPLIB Threads::Threads $<BUILD_INTERFACE:vimu_warnings>)
