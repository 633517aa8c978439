// A driving model file (.gdm). The input is the file without its 4-byte CRC32 trailer, which the
// harness appends, so that mutations reach the checks behind the CRC (docs/testing.md).
#include "core/nn/driving_model.hpp"
#include "core/nn/model_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static gd::nn::ThreadPool pool(1);
  try {
    auto file = gd::nn::ModelFile::parse(with_crc32(as_view(data, size)), "fuzz.gdm");
    gd::Problems warnings;
    (void)gd::nn::driving_model_from(file, pool, &warnings);
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
