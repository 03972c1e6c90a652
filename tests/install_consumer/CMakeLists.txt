# A stand-in for a VIO stack: finds an installed vimu and links vimu::host.
cmake_minimum_required(VERSION 3.25)
project(vimu_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(vimu REQUIRED)
add_executable(vimu_consumer main.cpp)
target_link_libraries(vimu_consumer PRIVATE vimu::host)
target_compile_definitions(vimu_consumer PRIVATE VIMU_DBC="${VIMU_DBC_FILE}")
