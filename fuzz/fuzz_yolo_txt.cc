// libFuzzer target: a YOLO pose label file (YoloKeypointsFromText). Only monocap::InputError is an
// accepted outcome; see fuzz_targets.h and docs/fuzzing.md.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  monocap::fuzz::FuzzYoloTxtInput(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
