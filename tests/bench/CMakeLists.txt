# Benchmarks (Google Benchmark) and the step counter used for callgrind and determinism.
add_executable(count_firmware_steps count_firmware_steps.cpp)
target_link_libraries(count_firmware_steps PRIVATE vimu_firmware vimu_warnings)
if(VIMU_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_firmware bench_firmware.cpp)
  target_link_libraries(bench_firmware PRIVATE vimu_firmware benchmark::benchmark vimu_warnings)
endif()
