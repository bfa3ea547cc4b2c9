# Google Benchmark micro-benchmarks of the beams/ geometry (umbra construction, classification,
# voxel traversal of a beam; shafts, candidate lists, the list ray test against Embree). Added by the top-level CMakeLists.txt when benchmark is found.
add_executable(beamrad_microbench beams_bench.cpp shaft_bench.cpp)
target_link_libraries(beamrad_microbench PRIVATE benchmark::benchmark beamrad_beams beamrad_options embree)
