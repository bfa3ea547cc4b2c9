# apps/: the beamrad tool, one file per subcommand over the libraries.
add_executable(beamrad
  main.cpp
  solve_command.cpp
  gen_command.cpp
  bench_command.cpp
  view_command.cpp
  shared_options.cpp)
target_include_directories(beamrad PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(beamrad PRIVATE beamrad_radiosity CLI11::CLI11 beamrad_options)
