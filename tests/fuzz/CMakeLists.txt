# libFuzzer targets, one per decoder. Built by the `fuzz` preset (clang, ASan + UBSan) and
# run for a bounded time by tools/test.sh with the seed corpus in corpus/<target>/.
foreach(target fuzz_classic_reassembly fuzz_fd_frame fuzz_cobs_stream fuzz_candump_line)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE vimu_host vimu_drivers vimu_protocol vimu_warnings)
endforeach()

# The trajectory and IMU file readers (host), with a bounded spline fit behind them.
add_executable(fuzz_trajectory_file fuzz_trajectory_file.cpp)
target_compile_options(fuzz_trajectory_file PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_trajectory_file PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_trajectory_file PRIVATE vimu_host vimu_warnings)
