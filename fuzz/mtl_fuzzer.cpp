// fuzz/mtl_fuzzer.cpp — libFuzzer target for the MTL part of the OBJ reader.
// What one input goes through: FuzzMtl in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh mtl.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzMtl(data, size);
  return 0;
}
