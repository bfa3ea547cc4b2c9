# fuzz/: one libFuzzer target per input reader (docs/FUZZING.md). Only with
# -DBEAMRAD_FUZZ=ON and clang; scripts/fuzz.sh builds and runs them.
foreach(target obj mtl ply off mgf sensors ies ldt)
  add_executable(${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(${target}_fuzzer PRIVATE beamrad_radiosity beamrad_options)
  target_compile_definitions(${target}_fuzzer PRIVATE BEAMRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
