// `import gaze --format tobii-tsv`: the tracker file (export.tsv).
#include "tests/fuzz/gaze_import_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gd::fuzz::import_gaze_bytes(gd::GazeFormat::tobii_tsv, "export.tsv", gd::fuzz::as_view(data, size));
  return 0;
}
