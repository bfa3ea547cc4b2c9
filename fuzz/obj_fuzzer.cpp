// fuzz/obj_fuzzer.cpp — libFuzzer target for the OBJ reader (radiosity/obj_reader.cpp).
// What one input goes through: FuzzObj in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh obj.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzObj(data, size);
  return 0;
}
