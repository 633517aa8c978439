// Opens the drive folder the harness wrote and, when it opens, touches what its readers produced.
#pragma once
#include <filesystem>

#include "core/drive/drive.hpp"
#include "core/gaze/gaze_map.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace gd::fuzz {

inline void open_drive(const std::filesystem::path& dir) {
  try {
    Problems problems;
    Drive d = Drive::open(dir, problems);
    (void)d.duration();
    (void)d.frame_at_time(0.15);
    for (long f = 0; f < d.frame_count() && f < 4; ++f) (void)real_gaze_map(d, f, 16, 8, GazeMapSettings{});
  }
  GD_FUZZ_EXPECTED_ERRORS
}

}  // namespace gd::fuzz
