// fuzz/ies_fuzzer.cpp — libFuzzer target for the IES LM-63 reader (radiosity/ies_reader.cpp).
// What one input goes through: FuzzIes in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh ies.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzIes(data, size);
  return 0;
}
