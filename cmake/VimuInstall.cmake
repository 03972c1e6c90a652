# Install: the vimu program, the public headers, the DBC, and a CMake package so that a
# VIO stack can find_package(vimu) and link vimu::host_receiver, vimu::host (or any other layer).
include(CMakePackageConfigHelpers)

install(TARGETS vimu_protocol vimu_firmware vimu_drivers vimu_host_receiver vimu_host vimu_host_io vimu_host_analysis vimu_host_profile vimu_host_status vimu_host_dataset vimu_host_bag
  EXPORT vimuTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(layer protocol firmware drivers host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/protocol/vimu.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/vimu)
install(EXPORT vimuTargets NAMESPACE vimu:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vimu)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vimuConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vimuConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vimu)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vimuConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vimuConfig.cmake ${PROJECT_BINARY_DIR}/vimuConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vimu)
