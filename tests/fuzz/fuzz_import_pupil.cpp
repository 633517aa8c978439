// `import gaze --format pupil`: the tracker file (gaze_positions.csv).
#include "tests/fuzz/gaze_import_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gd::fuzz::import_gaze_bytes(gd::GazeFormat::pupil, "gaze_positions.csv", gd::fuzz::as_view(data, size));
  return 0;
}
