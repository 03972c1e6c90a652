# vimu_protocol: the wire format. Depends on nothing; integer-only; no heap.
add_library(vimu_protocol STATIC
  src/classic.cpp
  src/classic_assembler.cpp
  src/cobs.cpp
  src/fd.cpp
  src/serial.cpp)
add_library(vimu::protocol ALIAS vimu_protocol)
target_include_directories(vimu_protocol PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vimu_protocol PRIVATE $<BUILD_INTERFACE:vimu_warnings>)
vimu_embedded_target(vimu_protocol)
set_target_properties(vimu_protocol PROPERTIES EXPORT_NAME protocol)
if(VIMU_MCU)  # 64-byte CRC tables instead of 1 KB (crc.hpp): the image's flash budget
  target_compile_definitions(vimu_protocol PUBLIC VIMU_PROTOCOL_SMALL_CRC_TABLES)
endif()
if(NOT VIMU_MCU)  # shared consumers on the PC; a bare-metal image is linked at fixed addresses
  set_target_properties(vimu_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
