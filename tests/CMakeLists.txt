# Tests. Labels: unit (fast, also run under ASan/UBSan), guard (embedded build rules),
# integration (programs and third-party tools end to end).
if(VIMU_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # a reference in some tests
  include(GoogleTest)

  # Tests that cross layers: a driver's frames through the host's decoder.
  add_executable(vimu_unit_tests unit/test_serial_reconnect.cpp)
  target_link_libraries(vimu_unit_tests PRIVATE vimu_host_receiver vimu_drivers GTest::gtest_main vimu_warnings)
  gtest_discover_tests(vimu_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

  # The core as the Cortex-M image builds it (portable 128-bit type, small capacities), on x86.
  if(TARGET vimu_firmware_portable)
    add_executable(vimu_portable_tests unit/test_portable_capacity.cpp unit/test_divide.cpp)
    target_link_libraries(vimu_portable_tests PRIVATE vimu_firmware_portable GTest::gtest_main vimu_warnings)
    gtest_discover_tests(vimu_portable_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
  # A library's own tests, in a program that links that library only (checked here): a test
  # there cannot reach past the layers the library may use.
  set(vimu_layer_tests "")
  function(vimu_layer_test program library)
    add_executable(${program} ${ARGN})
    target_link_libraries(${program} PRIVATE ${library} GTest::gtest_main vimu_warnings)
    gtest_discover_tests(${program} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
    set(vimu_layer_tests ${vimu_layer_tests} ${program} PARENT_SCOPE)
  endfunction()
  vimu_layer_test(vimu_protocol_tests vimu_protocol unit/test_crc_cobs.cpp unit/test_golden.cpp)
  target_compile_definitions(vimu_protocol_tests PRIVATE VIMU_GOLDEN_FILE="${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_frames.txt")
  vimu_layer_test(vimu_firmware_tests vimu_firmware unit/test_divide.cpp unit/test_firmware_emulator.cpp unit/test_firmware_math.cpp unit/test_firmware_nonlinearity.cpp
    unit/test_wide_integer.cpp)
  target_link_libraries(vimu_firmware_tests PRIVATE Eigen3::Eigen)  # the course's double-precision reference
  vimu_layer_test(vimu_drivers_tests vimu_drivers unit/test_candump.cpp unit/test_links.cpp unit/test_sync_signals.cpp)
  target_compile_definitions(vimu_drivers_tests PRIVATE VIMU_EXPECTED_GPIOD_API="$<IF:$<BOOL:${VIMU_LIBGPIOD_V2}>,2.x,1.x>")
  vimu_layer_test(vimu_drivers_http_tests vimu_drivers_http unit/test_metrics_server.cpp)
  vimu_layer_test(vimu_board_common_tests vimu_board_common unit/test_board_settings.cpp)
  vimu_layer_test(vimu_host_receiver_tests vimu_host_receiver unit/test_clock.cpp unit/test_signals_units.cpp unit/test_stream_guard.cpp
    unit/test_stream_guard_chance.cpp)
  vimu_layer_test(vimu_host_tests vimu_host
    unit/test_allan_estimator.cpp
    unit/reference/previous_streaming_allan.cpp
    unit/test_allan_fit.cpp
    unit/test_allan_likelihood.cpp
    unit/test_camera.cpp
    unit/test_clock_and_integration.cpp
    unit/test_decimal_text.cpp
    unit/reference/previous_decimal_text.cpp
    unit/test_host_daemon.cpp
    unit/test_line_reader.cpp
    unit/test_motion.cpp
    unit/test_noise_model.cpp
    unit/test_outlier_screen.cpp
    unit/test_spline.cpp
    unit/test_still_start.cpp
    unit/test_texture.cpp)
  vimu_layer_test(vimu_host_io_tests vimu_host_io unit/test_host_io.cpp)
  vimu_layer_test(vimu_host_profile_tests vimu_host_profile unit/test_host_profile.cpp)
  vimu_layer_test(vimu_host_analysis_tests vimu_host_analysis unit/test_host_analysis.cpp)
  vimu_layer_test(vimu_host_status_tests vimu_host_status unit/test_host_status.cpp)
  vimu_layer_test(vimu_host_dataset_tests vimu_host_dataset unit/test_host_dataset.cpp)
  vimu_layer_test(vimu_host_bag_tests vimu_host_bag unit/test_host_bag.cpp)
  vimu_layer_test(vimu_board_linux_tests vimu_board_linux unit/test_board_linux.cpp)
  foreach(layer_test IN LISTS vimu_layer_tests)
    get_target_property(_links ${layer_test} LINK_LIBRARIES)
    list(FILTER _links EXCLUDE REGEX "^(GTest::gtest_main|vimu_warnings|Eigen3::Eigen)$")  # Eigen: a reference only
    list(LENGTH _links _count)
    if(NOT _count EQUAL 1)
      message(FATAL_ERROR "${layer_test} links ${_links}: a layer's test program links its layer only")
    endif()
    list(APPEND _tested_layers ${_links})
  endforeach()
  foreach(layer IN LISTS VIMU_LAYERS)
    if(TARGET ${layer} AND NOT layer IN_LIST _tested_layers)
      message(FATAL_ERROR "${layer} has no test program of its own (vimu_layer_test)")
    endif()
  endforeach()

  # Every program of the tests labelled unit: what the ASan preset builds and runs.
  add_custom_target(unit_test_programs)
  add_dependencies(unit_test_programs vimu_unit_tests ${vimu_layer_tests})
  if(TARGET vimu_portable_tests)
    add_dependencies(unit_test_programs vimu_portable_tests)
  endif()

  # Long statistical checks of the firmware (release build only; too slow under ASan).
  add_executable(vimu_statistics_tests
    unit/test_allan_memory.cpp
    unit/test_error_terms_statistics.cpp
    unit/test_gaussian_statistics.cpp
    unit/test_motion_statistics.cpp
    unit/test_noise_statistics.cpp
    unit/test_random_walk_coverage_statistics.cpp)
  target_link_libraries(vimu_statistics_tests PRIVATE vimu_firmware vimu_host GTest::gtest_main vimu_warnings)
  gtest_discover_tests(vimu_statistics_tests PROPERTIES LABELS statistics DISCOVERY_TIMEOUT 60)

  # The embedded guard bites: a file using double does not compile with the firmware flags.
  if(VIMU_HAVE_GENERAL_REGS_ONLY)
    add_test(NAME guard.float_rejected_by_firmware_flags
      COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 ${VIMU_EMBEDDED_FLAGS} -c -o ${CMAKE_CURRENT_BINARY_DIR}/uses_double.o
              ${CMAKE_CURRENT_SOURCE_DIR}/guard/uses_double.cpp)
    set_tests_properties(guard.float_rejected_by_firmware_flags PROPERTIES WILL_FAIL TRUE LABELS guard)
    # ... and the same command accepts the file without -mgeneral-regs-only (the test above
    # fails for the right reason, not for a broken command line).
    add_test(NAME guard.float_accepted_without_guard
      COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -c -o ${CMAKE_CURRENT_BINARY_DIR}/uses_double.o ${CMAKE_CURRENT_SOURCE_DIR}/guard/uses_double.cpp)
    set_tests_properties(guard.float_accepted_without_guard PROPERTIES LABELS guard)
  endif()
  add_test(NAME guard.no_heap_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
            "-DLIBRARIES=$<TARGET_FILE:vimu_firmware>;$<TARGET_FILE:vimu_protocol>"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_no_heap_symbols.cmake)
  set_tests_properties(guard.no_heap_symbols PROPERTIES LABELS guard)
  # Files under 500 lines, functions under 80 (today's exceptions may only shrink).
  find_program(VIMU_GUARD_PYTHON NAMES python3 REQUIRED)
  add_test(NAME guard.source_sizes
    COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_sizes.py ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/guard/size_allowance.txt)
  add_test(NAME guard.source_sizes_measure_bites
    COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_sizes.py --self-test)
  set_tests_properties(guard.source_sizes guard.source_sizes_measure_bites PROPERTIES LABELS guard)
  # The command-line program stays a thin shell: tools/ at most 15 % of the non-test C++ lines.
  add_test(NAME guard.tools_share COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_tools_share.py ${PROJECT_SOURCE_DIR})
  add_test(NAME guard.tools_share_counts COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_tools_share.py --self-test)
  set_tests_properties(guard.tools_share guard.tools_share_counts PROPERTIES LABELS guard)
  # Error-term names only in the protocol's term table (and the check can fail).
  add_test(NAME guard.term_names COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_term_names.py ${PROJECT_SOURCE_DIR})
  add_test(NAME guard.term_names_bite COMMAND ${VIMU_GUARD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_term_names.py --self-test)
  set_tests_properties(guard.term_names guard.term_names_bite PROPERTIES LABELS guard)
  # Every C++ file as clang-format 14 writes it under .clang-format (skipped with another version).
  add_test(NAME guard.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_format.sh ${PROJECT_SOURCE_DIR})
  add_test(NAME guard.clang_format_bites COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/guard/check_format.sh --self-test)
  set_tests_properties(guard.clang_format guard.clang_format_bites PROPERTIES LABELS guard SKIP_RETURN_CODE 77)

  if(VIMU_BUILD_TOOLS)
    find_program(VIMU_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
    # integration.NAME: Debian's python3 runs SCRIPT (under tests/) with the vimu program and
    # ARGS; label integration, plus PROPERTIES (TIMEOUT, PROCESSORS, ...).
    function(vimu_program_test name script)
      cmake_parse_arguments(PARSE_ARGV 2 test "" "" "ARGS;PROPERTIES")
      add_test(NAME integration.${name}
        COMMAND ${VIMU_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:vimu> ${test_ARGS})
      set_tests_properties(integration.${name} PROPERTIES LABELS integration ${test_PROPERTIES})
    endfunction()
    # protocol/vimu.dbc is exactly what the code generates for the default profile.
    add_test(NAME integration.dbc_file_matches_code
      COMMAND ${CMAKE_COMMAND} -DVIMU=$<TARGET_FILE:vimu> -DDBC=${PROJECT_SOURCE_DIR}/protocol/vimu.dbc
              -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_dbc_file.cmake)
    set_tests_properties(integration.dbc_file_matches_code PROPERTIES LABELS integration)
    # A third-party decoder (python3-canmatrix) reads our frames through the DBC.
    vimu_program_test(canmatrix_decodes_like_vimu integration/test_dbc_canmatrix.py)
    vimu_program_test(decode_cli integration/test_decode_cli.py)
    vimu_program_test(allan_cli integration/test_allan_cli.py)
    vimu_program_test(allan_json integration/test_allan_json.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 300)
    vimu_program_test(number_words integration/test_number_words.py PROPERTIES TIMEOUT 300)
    vimu_program_test(no_silence integration/test_no_silence.py PROPERTIES TIMEOUT 300)
    vimu_program_test(files_safe integration/test_files_safe.py PROPERTIES TIMEOUT 300)
    vimu_program_test(allan_shapes integration/test_allan_shapes.py PROPERTIES TIMEOUT 300)
    vimu_program_test(profiles integration/test_profiles.py PROPERTIES TIMEOUT 600)
    vimu_program_test(twin integration/test_twin.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 PROCESSORS 2)
    vimu_program_test(motion integration/test_motion.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 900)
    vimu_program_test(synth integration/test_synth.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 900)
    # The camera side of synth against OpenCV and brute-force visibility.
    vimu_program_test(camera integration/test_camera.py PROPERTIES TIMEOUT 600 PROCESSORS 2)
    # The noise values of the VIO files are the fit's: calibrate over 20 seeds, the three writers, a real record.
    vimu_program_test(vio_noise integration/test_vio_noise.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 900 PROCESSORS 2)
    # The calibration files synth writes, read as Kalibr, Basalt and OpenVINS read them.
    vimu_program_test(vio_files integration/test_vio_files.py PROPERTIES TIMEOUT 600)
    # Images a front end tracks on every frame (OpenCV corners and KLT against the true flow),
    # from both rigs on the course and the real trajectories of ../shared/data.
    vimu_program_test(camera_tracking integration/test_tracking.py ARGS ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 1500 PROCESSORS 2)
    # ROS 2 bags read back by @mcap/core (wasm zstd/lz4), the foxglove ros2 CDR reader (npm, run by
    # nodejs) and a Python walk of the records; rosbag2 directories against their metadata.yaml.
    vimu_program_test(mcap integration/test_mcap.py ARGS ${CMAKE_BINARY_DIR}/npm PROPERTIES TIMEOUT 900)
    vimu_program_test(host integration/test_host.py PROPERTIES TIMEOUT 900)
    vimu_program_test(host_field integration/test_host_field.py PROPERTIES TIMEOUT 900)
    vimu_program_test(emulate_links integration/test_emulate_links.py
                      PROPERTIES TIMEOUT 900 ENVIRONMENT "VIMU_REPORT_DIR=${CMAKE_BINARY_DIR}")
    # Every numeric option of every subcommand (and emulate's YAML) against hostile values.
    vimu_program_test(cli_fuzz integration/test_cli_fuzz.py PROPERTIES TIMEOUT 900)
    # Odd frames and files as inputs, hostile names on every output (parsed back).
    vimu_program_test(hostile_io integration/test_hostile_io.py PROPERTIES TIMEOUT 900)
    # The firmware on a Cortex-M4 under qemu against the x86 build (tools/mcu.sh).
    add_test(NAME integration.mcu
      COMMAND ${VIMU_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mcu/test_mcu.py $<TARGET_FILE:vimu>
              $<TARGET_FILE:vimu_native_sim> $<TARGET_FILE:vimu_native_sim_portable> ${PROJECT_SOURCE_DIR})
    set_tests_properties(integration.mcu PROPERTIES LABELS "integration;mcu" TIMEOUT 900 SKIP_RETURN_CODE 77
      RUN_SERIAL TRUE)
    # cmake --install, then a separate project does find_package(vimu) and links vimu::host_receiver
    # (one program) and vimu::host (another).
    add_test(NAME integration.install_and_find_package
      COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check -DGENERATOR=${CMAKE_GENERATOR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_install.cmake)
    set_tests_properties(integration.install_and_find_package PROPERTIES LABELS integration)
  endif()
endif()

add_subdirectory(bench)

if(VIMU_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Real-kernel SocketCAN checks: built here, run inside qemu by tests/realkernel/run.sh.
add_executable(socketcan_check realkernel/socketcan_check.cpp)
target_link_libraries(socketcan_check PRIVATE vimu_drivers vimu_warnings)
set_target_properties(socketcan_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/realkernel)

# Compiled on its own in a unity build (the release preset): its file-local kPi meets another's.
set_source_files_properties(unit/test_motion.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
