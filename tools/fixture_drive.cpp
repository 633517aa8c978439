#include "tools/fixture_drive.hpp"

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/drive/drive_writer.hpp"

namespace gd::fixture {

cv::Mat fixture_frame(long index, int width, int height) {
  cv::Mat m(height, width, CV_8UC1, cv::Scalar(170));  // sky
  int horizon = height * 2 / 5;
  m.rowRange(horizon, height).setTo(90);  // ground
  double shift = 0.15 * width * std::sin(index * 0.2);
  std::vector<cv::Point> road = {{static_cast<int>(width / 2 + shift - 2), horizon},
                                 {static_cast<int>(width / 2 + shift + 2), horizon},
                                 {width - 1, height - 1},
                                 {0, height - 1}};
  cv::fillConvexPoly(m, road, cv::Scalar(60));
  cv::line(m, {static_cast<int>(width / 2 + shift), horizon}, {width / 2, height - 1}, cv::Scalar(230), 1);
  return m;
}

std::filesystem::path write_fixture_drive(const std::filesystem::path& dir, const FixtureOptions& o) {
  DriveMeta meta;
  meta.name = dir.filename().string();
  meta.track = o.track;
  meta.source = "fixture";
  meta.fps = o.fps;
  meta.width = o.width;
  meta.height = o.height;
  meta.frames = o.kind;
  if (o.gaze) meta.gaze = GazeInfo{o.gaze_hz, "fixture", "recorded"};
  DriveWriter w(dir, meta, true);
  for (long i = 0; i < o.frames; ++i) {
    FrameRow r;
    r.t = static_cast<double>(i) / o.fps;
    r.steering = 10.0 * std::sin(i * 0.2);
    r.speed = 25.0;
    for (auto [a, b] : o.overtake) r.overtake_button = r.overtake_button || (i >= a && i < b);
    r.recovery = false;
    if (o.kind == FrameKind::none)
      w.add_frame_row(r);
    else
      w.add_frame(r, fixture_frame(i, o.width, o.height));
  }
  if (o.gaze) {
    std::mt19937 rng(o.seed);
    std::normal_distribution<float> noise(0.f, 0.01f);
    std::vector<GazeSample> g;
    double end = static_cast<double>(o.frames) / o.fps;
    for (long k = 0; k / o.gaze_hz < end; ++k) {
      GazeSample s;
      s.t = k / o.gaze_hz;
      s.valid = (k % 37) != 5;  // a few percent invalid, like blinks
      long frame = static_cast<long>(s.t * o.fps);
      s.x = s.valid ? 0.5f + 0.15f * static_cast<float>(std::sin(frame * 0.2)) + noise(rng) : NAN;
      s.y = s.valid ? 0.42f + noise(rng) : NAN;
      g.push_back(s);
    }
    w.set_gaze(std::move(g));
  }
  w.finish();
  return dir;
}

void write_fixture_dataset(const std::filesystem::path& dir, FixtureOptions o, unsigned unseen_seed) {
  o.track = "T1";
  write_fixture_drive(dir / "T1_01", o);
  o.track = "T3";
  o.seed = unseen_seed;
  write_fixture_drive(dir / "T3_01", o);
  std::ofstream(dir / "dataset.json") << R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":["T3"]})";
}

}  // namespace gd::fixture
