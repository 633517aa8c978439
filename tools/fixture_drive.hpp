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
// A dataset of two fixture drives, T1_01 on the seen track T1 and T3_01 on the unseen T3 (`o` with
// its track set and seed `unseen_seed`), and the dataset.json that says so.
void write_fixture_dataset(const std::filesystem::path& dir, FixtureOptions o = {}, unsigned unseen_seed = 1);
cv::Mat fixture_frame(long index, int width, int height);

}  // namespace gd::fixture
