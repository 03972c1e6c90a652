# Strict warnings for project code only (third-party headers are included as SYSTEM).
add_library(vimu_warnings INTERFACE)
target_compile_options(vimu_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror)
