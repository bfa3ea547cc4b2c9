// fuzz/ply_fuzzer.cpp — libFuzzer target for the PLY reader (radiosity/ply_reader.cpp).
// What one input goes through: FuzzPly in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh ply.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzPly(data, size);
  return 0;
}
