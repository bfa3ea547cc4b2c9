# tests/install/consumer: a project outside beamrad that uses the installed
# libraries through find_package(beamrad) (tests/install/installed_default_scene.sh).
cmake_minimum_required(VERSION 3.20)
project(beamrad_consumer LANGUAGES C CXX)  # C: VTK's config finds MPI::MPI_C
set(CMAKE_CXX_STANDARD 17)
find_package(beamrad CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE beamrad::transport beamrad::io)
