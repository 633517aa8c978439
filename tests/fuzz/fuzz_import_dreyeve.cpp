// `import gaze --format dreyeve`: the tracker file (etg_samples.txt).
#include "tests/fuzz/gaze_import_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gd::fuzz::import_gaze_bytes(gd::GazeFormat::dreyeve, "etg_samples.txt", gd::fuzz::as_view(data, size));
  return 0;
}
