# The receiving side as libraries. They depend on vimu_protocol and Eigen (no links: those are
# drivers/, wired up by tools/).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)  # the fit scheduler's worker (std::async)

# vimu_host_receiver: what a VIO stack links to take frames from a link: the receiver, the bus
# decoder and stream guard (every frame's verdict, restarts, resyncs), the clock aligner, SI
# units and the signal checks. No estimator, renderer or log writer.
add_library(vimu_host_receiver STATIC
  src/bus_decoder.cpp
  src/clock/clock_aligner.cpp
  src/receiver.cpp
  src/signal_checks.cpp
  src/stream/stream_guard.cpp
  src/stream/stream_guard_info.cpp
  src/units.cpp)
add_library(vimu::host_receiver ALIAS vimu_host_receiver)
target_include_directories(vimu_host_receiver PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vimu_host_receiver PUBLIC vimu_protocol Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_receiver PROPERTIES EXPORT_NAME host_receiver POSITION_INDEPENDENT_CODE ON)

# vimu_host: the rest of the receiving side on top of the receiver: the daemon (node pipelines,
# alarms, fit scheduling), Allan estimators and fits, noise sources, splines, camera model and
# renderer, strapdown integration, durable logs and the MCAP writer, text parsing.
add_library(vimu_host STATIC
  src/allan/block_likelihood.cpp
  src/allan/block_means.cpp
  src/allan/chi_squared.cpp
  src/allan/model_fit.cpp
  src/allan/model_fit_problem.cpp
  src/allan/model_intervals.cpp
  src/allan/noise_fit.cpp
  src/allan/noise_terms.cpp
  src/allan/segmented_allan.cpp
  src/allan/streaming_allan.cpp
  src/camera/camera_model.cpp
  src/camera/landmarks.cpp
  src/camera/observations.cpp
  src/camera/renderer.cpp
  src/camera/texture.cpp
  src/daemon/alarms.cpp
  src/daemon/fit_scheduler.cpp
  src/daemon/host_daemon.cpp
  src/daemon/latency_histogram.cpp
  src/daemon/node_pipeline.cpp
  src/daemon/noise_monitor.cpp
  src/daemon/status_text.cpp
  src/geometry/so3.cpp
  src/integration/strapdown.cpp
  src/logging/durable_log.cpp
  src/logging/mcap_writer.cpp
  src/logging/ros2_bag.cpp
  src/logging/ros2_messages.cpp
  src/motion/difference_noise.cpp
  src/motion/noise_source.cpp
  src/motion/outlier_screen.cpp
  src/motion/reference_imu.cpp
  src/motion/still_detector.cpp
  src/spline/gyro_comparison.cpp
  src/spline/pose_spline.cpp
  src/spline/spline_fit.cpp
  src/spline/still_start.cpp
  src/text/decimal_text.cpp
  src/text/line_reader.cpp
  src/text/number_format.cpp
  src/trajectory/dataset_files.cpp
  src/trajectory/euroc_format.cpp)
add_library(vimu::host ALIAS vimu_host)
target_include_directories(vimu_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vimu_host PUBLIC vimu_host_receiver vimu_protocol Eigen3::Eigen PRIVATE Threads::Threads $<BUILD_INTERFACE:vimu_warnings>)
# Eigen is most of every translation unit's parse: parsed once, precompiled (VIMU_PCH=OFF: not).
if(VIMU_PCH)
  target_precompile_headers(vimu_host PRIVATE <Eigen/Dense> <algorithm> <cmath> <string> <vector>)
endif()
set_target_properties(vimu_host PROPERTIES EXPORT_NAME host POSITION_INDEPENDENT_CODE ON UNITY_BUILD_MODE GROUP)
# A unity build (the release preset) compiles each of these groups of files as one translation
# unit (a file in no group compiles on its own). The Allan files are one group, so Eigen's dense
# products, which the fits instantiate, are compiled once for all of them. It is the longest
# unit of the build (20-23 s) and starts first: ninja starts ready jobs in the order of its
# manifest, where CMake 3.25 writes host_0 first (as batches, it came last and set the end of
# a 2-core build: docs/testing.md).
set(vimu_host_unity_groups
  "src/allan/block_likelihood.cpp src/allan/block_means.cpp src/allan/chi_squared.cpp src/allan/model_fit.cpp src/allan/model_fit_problem.cpp src/allan/model_intervals.cpp src/allan/noise_fit.cpp src/allan/noise_terms.cpp src/allan/segmented_allan.cpp src/allan/streaming_allan.cpp"
  "src/camera/camera_model.cpp src/camera/landmarks.cpp src/camera/observations.cpp src/camera/renderer.cpp src/camera/texture.cpp src/daemon/alarms.cpp src/daemon/fit_scheduler.cpp src/daemon/host_daemon.cpp"
  "src/daemon/latency_histogram.cpp src/daemon/node_pipeline.cpp src/daemon/noise_monitor.cpp src/daemon/status_text.cpp src/geometry/so3.cpp src/integration/strapdown.cpp src/logging/durable_log.cpp src/logging/mcap_writer.cpp"
  "src/logging/ros2_bag.cpp src/logging/ros2_messages.cpp src/motion/difference_noise.cpp src/motion/noise_source.cpp src/motion/outlier_screen.cpp src/motion/reference_imu.cpp src/motion/still_detector.cpp src/spline/gyro_comparison.cpp src/spline/pose_spline.cpp src/spline/spline_fit.cpp src/spline/still_start.cpp"
  "src/text/decimal_text.cpp src/text/line_reader.cpp src/text/number_format.cpp src/trajectory/dataset_files.cpp src/trajectory/euroc_format.cpp")
set(group_index 0)
foreach(group IN LISTS vimu_host_unity_groups)
  separate_arguments(group_files UNIX_COMMAND "${group}")
  set_source_files_properties(${group_files} PROPERTIES UNITY_GROUP "host_${group_index}")
  math(EXPR group_index "${group_index} + 1")
endforeach()

# vimu_host_io: record readers (EuRoC imu0, plain columns, CAN logs of vimu frames through the
# caller's line parser), gzip input, and the guards of the user's files (an output that is an
# input, a folder that holds another run). What a VIO stack links to read a record into the Allan
# estimator; the receiver does not need it.
find_package(ZLIB REQUIRED)  # Debian's zlib1g-dev: gzip-compressed records read as they are
find_package(fmt REQUIRED)
add_library(vimu_host_io STATIC src/io/dbc_text.cpp src/io/initial_state.cpp src/io/input_file.cpp src/io/output_folder.cpp src/io/path_guard.cpp src/io/record_reader.cpp
  src/io/session_folder.cpp src/io/timed_rows.cpp)
add_library(vimu::host_io ALIAS vimu_host_io)
target_link_libraries(vimu_host_io PUBLIC vimu_host fmt::fmt PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_io PROPERTIES EXPORT_NAME host_io POSITION_INDEPENDENT_CODE ON)

# vimu_host_analysis: what vimu reports about a record's noise (the Allan pipeline, the fit per
# channel, the table, the JSON, the VIO configs' values) and the VIO calibration files' texts.
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
add_library(vimu_host_analysis STATIC
  src/analysis/allan_pipeline.cpp
  src/analysis/noise_json.cpp
  src/analysis/noise_report.cpp
  src/analysis/vio_noise.cpp
  src/vio/vio_files.cpp)
add_library(vimu::host_analysis ALIAS vimu_host_analysis)
target_link_libraries(vimu_host_analysis PUBLIC vimu_host_io vimu_host PRIVATE fmt::fmt nlohmann_json::nlohmann_json yaml-cpp Threads::Threads $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_analysis PROPERTIES EXPORT_NAME host_analysis POSITION_INDEPENDENT_CODE ON)

# vimu_host_status: status sinks for the daemon: JSON lines (a durable file or stdout), the live
# view on a terminal, alarm events on stderr.
add_library(vimu_host_status STATIC src/status/status_sinks.cpp)
add_library(vimu::host_status ALIAS vimu_host_status)
target_link_libraries(vimu_host_status PUBLIC vimu_host PRIVATE fmt::fmt nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_status PROPERTIES EXPORT_NAME host_status POSITION_INDEPENDENT_CODE ON)

# vimu_host_bag: the ROS 2 bag a command writes (an MCAP file or a rosbag2 directory) and the
# table of its chunk compressions (none; lz4: Debian's liblz4; zstd: Debian's libzstd).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(vimu_host_bag STATIC src/logging/bag_files.cpp src/logging/dataset_bag.cpp src/logging/mcap_compression.cpp)
add_library(vimu::host_bag ALIAS vimu_host_bag)
target_link_libraries(vimu_host_bag PUBLIC vimu_host_analysis vimu_host_io vimu_host PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_bag PROPERTIES EXPORT_NAME host_bag POSITION_INDEPENDENT_CODE ON)

# vimu_host_dataset: what a synthesized VIO dataset is written as: the EuRoC folders (imu0,
# ground truth, sensor.yaml), each camera's poses, features and rendered PNG images, the rig
# from a built-in profile or a Kalibr camchain.
find_package(PNG REQUIRED)  # Debian's libpng-dev: the rendered camera images
add_library(vimu_host_dataset STATIC src/dataset/camera_output.cpp src/dataset/camera_rig.cpp src/dataset/euroc_dataset.cpp
  src/dataset/png_file.cpp src/dataset/test_pattern.cpp)
add_library(vimu::host_dataset ALIAS vimu_host_dataset)
target_link_libraries(vimu_host_dataset PUBLIC vimu_host_io vimu_host yaml-cpp PRIVATE fmt::fmt PNG::PNG ZLIB::ZLIB Threads::Threads
  $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_dataset PROPERTIES EXPORT_NAME host_dataset POSITION_INDEPENDENT_CODE ON)

# vimu_host_profile: device profiles (a custom IMU's rate, ranges and error model, in SI units)
# as YAML files, their Allan view, and the digital twin fitted from an analysed record. What a
# VIO stack links to read a twin.yaml; the emulator's fixed-point form of a profile is tools'.
add_library(vimu_host_profile STATIC src/profile/profile_file.cpp src/profile/profile_model.cpp src/profile/twin_profile.cpp)
add_library(vimu::host_profile ALIAS vimu_host_profile)
target_link_libraries(vimu_host_profile PUBLIC vimu_host_analysis vimu_host_io vimu_host PRIVATE fmt::fmt yaml-cpp Threads::Threads $<BUILD_INTERFACE:vimu_warnings>)
set_target_properties(vimu_host_profile PROPERTIES EXPORT_NAME host_profile POSITION_INDEPENDENT_CODE ON)

# The libraries that write reports, status, profiles, datasets and bags run once per command or
# per output line, not per sample of a fit: -O1 as the program (their cost in a cold build of
# vimu is about a fifth; docs/testing.md). The per-sample code (vimu_host, vimu_host_io) is -O3.
foreach(library vimu_host_analysis vimu_host_status vimu_host_profile vimu_host_dataset vimu_host_bag)
  target_compile_options(${library} PRIVATE "$<$<CONFIG:Release>:-O1>")
endforeach()
# The host's precompiled header (Eigen, the standard headers) serves vimu_host_io; the output
# libraries share one that adds what each of them parses (JSON, YAML, fmt).
if(VIMU_PCH)
  target_precompile_headers(vimu_host_io REUSE_FROM vimu_host)
  target_precompile_headers(vimu_host_analysis PRIVATE <Eigen/Dense> <algorithm> <cmath> <string> <vector> <nlohmann/json.hpp>
                            <yaml-cpp/yaml.h> <fmt/format.h>)
  foreach(library vimu_host_status vimu_host_profile vimu_host_dataset vimu_host_bag)
    target_precompile_headers(${library} REUSE_FROM vimu_host_analysis)
  endforeach()
endif()
