// dataset.json of a dataset holding the fixed drive; its splits and model paths.
#include "core/drive/dataset.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const bool made = (write_fixed_drive("dataset/T1_01"), true);
  (void)made;
  write_bytes(scratch() / "dataset" / "dataset.json", as_view(data, size));
  try {
    gd::Problems problems;
    gd::Dataset ds = gd::Dataset::open(scratch() / "dataset", problems);
    (void)ds.split_of("T1");
    (void)ds.model_path();
    (void)ds.gaze_model_path();
    (void)gd::dataset_json(ds.meta()).dump();
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
