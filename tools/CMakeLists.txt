# The vimu program: one binary, one subcommand per job. May use every layer.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # Debian's nlohmann-json3-dev: every JSON the tools write
find_package(Threads REQUIRED)  # allan and twin fits on every core (host/analysis/parallel_for.hpp)

add_executable(vimu
  main.cpp
  options/cli.cpp
  allan_command.cpp
  allan_report.cpp
  busload_command.cpp
  calibrate_command.cpp
  dbc_command.cpp
  decode_command.cpp
  demo_command.cpp
  emulate/emulate_command.cpp
  emulate/emulate_settings.cpp
  host/host_command.cpp
  integrate_command.cpp
  io/bag_output.cpp
  profile/profile_config.cpp
  pattern_command.cpp
  plot_command.cpp
  synth/imu_comparison.cpp
  synth/synth_cameras.cpp
  synth/synth_command.cpp
  synth/synth_motion.cpp
  vio/vio_folder.cpp)
target_include_directories(vimu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(vimu PRIVATE VIMU_VERSION="${PROJECT_VERSION}"
  VIMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VIMU_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/vimu")
target_link_libraries(vimu PRIVATE vimu_board_linux vimu_board_common vimu_firmware vimu_host_bag vimu_host_dataset vimu_host_profile vimu_host_status vimu_host_analysis vimu_host_io vimu_host vimu_drivers vimu_drivers_http vimu_protocol CLI11::CLI11 fmt::fmt yaml-cpp nlohmann_json::nlohmann_json Threads::Threads vimu_warnings)
install(TARGETS vimu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES allan_plot.py integration_plot.py trajectory_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/vimu)
# A unity build (the release preset) compiles these groups of files as one translation unit each
# (their headers read once per group); a file in no group is compiled on its own. A new file's
# file-local names must not meet its group's (nor overload them: a call could silently take the
# other file's function).
set_target_properties(vimu PROPERTIES UNITY_BUILD_MODE GROUP)
set(vimu_unity_groups
  "integrate_command.cpp io/bag_output.cpp profile/profile_config.cpp pattern_command.cpp plot_command.cpp synth/imu_comparison.cpp synth/synth_cameras.cpp synth/synth_command.cpp synth/synth_motion.cpp calibrate_command.cpp"
  "main.cpp allan_command.cpp allan_report.cpp busload_command.cpp dbc_command.cpp decode_command.cpp demo_command.cpp emulate/emulate_command.cpp emulate/emulate_settings.cpp host/host_command.cpp vio/vio_folder.cpp")
set(group_index 0)
foreach(group IN LISTS vimu_unity_groups)
  separate_arguments(group_files UNIX_COMMAND "${group}")
  set_source_files_properties(${group_files} PROPERTIES UNITY_GROUP "tools_${group_index}")
  math(EXPR group_index "${group_index} + 1")
endforeach()
# Release builds: this program parses arguments and wires the libraries together, whose code
# (built -O3) does the per-sample work, so it is compiled at -O1 (5 s less of a 60 s build; the
# commands run as fast: docs/testing.md). CLI11 (header-only in Debian,
# a third of the program's code, run once per command) is at -Og: 6.0 s to compile instead of
# 7.7 s at -Os and 10.7 s at -O3, 250 KB of code (187 KB at -Os, 343 KB at -O3).
target_compile_options(vimu PRIVATE "$<$<CONFIG:Release>:-O1>")
set_source_files_properties(options/cli.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-Og>")
