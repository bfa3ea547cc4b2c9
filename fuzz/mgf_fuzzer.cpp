// fuzz/mgf_fuzzer.cpp — libFuzzer target for the MGF reader (radiosity/mgf_reader.cpp).
// What one input goes through: FuzzMgf in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh mgf.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzMgf(data, size);
  return 0;
}
