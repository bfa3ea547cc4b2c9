// fuzz/off_fuzzer.cpp — libFuzzer target for the OFF reader (radiosity/ply_reader.cpp).
// What one input goes through: FuzzOff in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh off.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzOff(data, size);
  return 0;
}
