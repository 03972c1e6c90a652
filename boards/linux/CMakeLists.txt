# vimu_board_linux: the Linux board behind `vimu emulate` (tick clock, links, fault injection,
# GPIO sync lines). The core and the drivers; no command-line parsing (tools/ does that).
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the run report (--report-json)
add_library(vimu_board_linux STATIC src/linux_board.cpp src/fault_injector.cpp)
target_include_directories(vimu_board_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vimu_board_linux PUBLIC vimu_firmware vimu_drivers vimu_protocol PRIVATE fmt::fmt nlohmann_json::nlohmann_json vimu_warnings)
