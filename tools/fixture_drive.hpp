// Deterministic little drives for tests: a road-like picture per frame, steering that follows a
// sine, gaze at 60 Hz near the horizon with a few invalid samples, and overtake-button runs.
#pragma once
#include <filesystem>
#include <utility>
#include <vector>

#include "core/drive/drive.hpp"

namespace gd::fixture {

struct FixtureOptions {
  long frames = 40;
  double fps = 10;
  int width = 64, height = 32;
  FrameKind kind = FrameKind::png;
  bool gaze = true;
  double gaze_hz = 60;
  std::vector<std::pair<long, long>> overtake = {{10, 20}};  // [start, end) runs of overtake_button
  std::string track = "T1";
  unsigned seed = 1;
};

// Writes a drive folder through DriveWriter and returns its path.
std::filesystem::path write_fixture_drive(const std::filesystem::path& dir, const FixtureOptions& o = {});
cv::Mat fixture_frame(long index, int width, int height);

}  // namespace gd::fixture
