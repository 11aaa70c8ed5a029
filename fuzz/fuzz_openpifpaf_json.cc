// libFuzzer target: OpenPifPaf predictions (OpenPifPafKeypointsFromText). Only monocap::InputError
// is an accepted outcome; see fuzz_targets.h and docs/fuzzing.md.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  monocap::fuzz::FuzzOpenPifPafJsonInput(
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
