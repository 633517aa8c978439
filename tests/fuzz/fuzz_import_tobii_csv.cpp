// `import gaze --format tobii`: the tracker file (4Ctest.csv).
#include "tests/fuzz/gaze_import_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gd::fuzz::import_gaze_bytes(gd::GazeFormat::tobii, "4Ctest.csv", gd::fuzz::as_view(data, size));
  return 0;
}
