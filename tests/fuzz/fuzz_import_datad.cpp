// `import gaze --format datad --frame-size 5760x1010`: the tracker file (feature_0.csv).
#include "tests/fuzz/gaze_import_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gd::GazeReadOptions options;
  options.frame_size = gd::FrameSize{5760, 1010};
  gd::fuzz::import_gaze_bytes(gd::GazeFormat::datad, "feature_0.csv", gd::fuzz::as_view(data, size), options);
  return 0;
}
