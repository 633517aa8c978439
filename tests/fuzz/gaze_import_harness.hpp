// The shared body of the gaze importers' harnesses: the fuzzed tracker file is read by its format's
// reader and then goes through the shared steps of `import gaze` (time check, rate, both alignments
// onto the fixed drive's frames, overlap), without writing the drive.
#pragma once
#include "core/import/gaze_import.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace gd::fuzz {

inline void import_gaze_bytes(GazeFormat format, const std::string& file_name, std::string_view bytes,
                              GazeReadOptions options = {}) {
  static const auto dir = fresh_dir("import");
  const auto path = (dir / file_name).string();
  write_bytes(path, bytes);
  static const std::vector<FrameRow> frames = {
      {0, 0, 0, false, false}, {0.1, 0, 0, false, false}, {0.2, 0, 0, false, false}};
  try {
    ImportReport report;
    RawGaze raw = read_gaze_file(format, path, options, report);
    check_gaze_times(raw, path);
    double rate = 0, median = 0;
    measure_rate(raw.samples, rate, median);
    for (auto align : {GazeAlign::time, GazeAlign::index}) {
      std::string description;
      GazeAlignment a;
      a.align = align;
      try {
        auto samples = align_gaze(raw, frames, 10.0, a, path, description);
        (void)time_overlap(samples, frames);
      }
      GD_FUZZ_EXPECTED_ERRORS
    }
  }
  GD_FUZZ_EXPECTED_ERRORS
}

}  // namespace gd::fuzz
