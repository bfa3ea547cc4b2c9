// fuzz/ldt_fuzzer.cpp — libFuzzer target for the EULUMDAT reader (radiosity/eulumdat_reader.cpp).
// What one input goes through: FuzzLdt in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh ldt.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzLdt(data, size);
  return 0;
}
