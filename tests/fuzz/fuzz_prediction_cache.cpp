// A prediction cache (.gazedrop/predictions-<key>.bin) of a 3-frame drive, without its CRC32 trailer
// (the harness appends it, docs/testing.md).
#include "core/infer/result_cache.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = fresh_dir("drive");
  std::filesystem::create_directories(dir / ".gazedrop");
  write_bytes(dir / ".gazedrop" / (std::string("predictions-") + kPredictionKey + ".bin"),
              with_crc32(as_view(data, size)));
  try {
    (void)gd::load_prediction_cache(dir, kPredictionKey, kFixedFrames);
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
