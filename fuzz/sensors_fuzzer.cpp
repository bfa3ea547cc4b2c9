// fuzz/sensors_fuzzer.cpp — libFuzzer target for the sensors CSV parser (radiosity/sensors.cpp).
// What one input goes through: FuzzSensors in fuzz/harness.h (InputError is caught
// there; anything else reaching libFuzzer is a finding). Run: scripts/fuzz.sh sensors.
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  beamrad::fuzz::FuzzSensors(data, size);
  return 0;
}
