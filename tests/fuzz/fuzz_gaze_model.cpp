// A gaze model file (.gdm), without its CRC32 trailer (the harness appends it, docs/testing.md).
#include "core/nn/gaze_model.hpp"
#include "core/nn/model_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static gd::nn::ThreadPool pool(1);
  try {
    auto file = gd::nn::ModelFile::parse(with_crc32(as_view(data, size)), "fuzz.gdm");
    (void)gd::nn::gaze_model_from(file, pool, "fuzz");
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
