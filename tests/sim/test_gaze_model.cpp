// The simulated eye tracker: rate, losses, fixation statistics, where the gaze lands, and that the
// gaze follows the road's curvature (what gaze-modulated dropout exploits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/sim/gaze_model.hpp"
#include "core/sim/sim_drive.hpp"

using namespace gd::sim;

namespace {

struct GazeRun {
  std::vector<FrameLog> frames;
  std::vector<gd::GazeSample> gaze;
  std::vector<cv::Mat> labels;  // per frame, when rendered
  std::vector<double> fixations, saccades;
};

// Drives with the expert and records gaze (and, optionally, the label image of every frame).
GazeRun drive(const char* track, double seconds, double fps, TrafficDensity traffic, bool labels) {
  ScenarioConfig c;
  c.track = track;
  c.seed = 21;
  c.traffic = traffic;
  c.fps = fps;
  c.road_length = 40 * seconds + 2000;
  Scenario sc(c);
  ExpertOptions eo;
  eo.seed = 3;
  ExpertDriver expert(eo);
  expert.reset(sc);
  GazeModel gaze(17);
  sc.set_tick_observer(60, [&](const Scenario& s) { gaze.sample(s, expert.intent()); });
  GazeRun r;
  cv::Mat image, lab;
  const long n = std::lround(seconds * fps);
  for (long i = 0; i < n; ++i) {
    const ExpertDecision d = expert.decide(sc);
    FrameLog f;
    f.row.t = static_cast<double>(i) / fps;
    f.row.steering = d.label_deg;
    f.status = sc.status();
    f.intent = expert.intent();
    r.frames.push_back(f);
    if (labels) {
      sc.render(image, &lab);
      r.labels.push_back(lab.clone());
    }
    sc.set_cruise_speed(d.cruise_speed);
    sc.step(d.steering_deg);
  }
  r.gaze = gaze.samples();
  r.fixations = gaze.fixation_durations();
  r.saccades = gaze.saccade_durations();
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(GazeModel, SixtyHertzWithAFewPercentInvalid) {
  const GazeRun r = drive("T1", 60, 20, TrafficDensity::light, false);
  ASSERT_EQ(r.gaze.size(), 3600u);
  long invalid = 0;
  for (std::size_t k = 0; k < r.gaze.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.gaze[k].t, static_cast<double>(k) / 60.0);
    if (!r.gaze[k].valid) {
      ++invalid;
      EXPECT_TRUE(std::isnan(r.gaze[k].x));
      continue;
    }
    EXPECT_GE(r.gaze[k].x, 0.f);
    EXPECT_LE(r.gaze[k].x, 1.f);
    EXPECT_GE(r.gaze[k].y, 0.f);
    EXPECT_LE(r.gaze[k].y, 1.f);
  }
  const double share = static_cast<double>(invalid) / 3600.0;
  EXPECT_GT(share, 0.01);
  EXPECT_LT(share, 0.09);
  // Fixations of a few hundred ms, saccades of tens of ms.
  EXPECT_GT(r.fixations.size(), 100u);
  EXPECT_GT(median(r.fixations), 0.2);
  EXPECT_LT(median(r.fixations), 0.45);
  EXPECT_GT(median(r.saccades), 0.021);
  EXPECT_LT(median(r.saccades), 0.08);
  EXPECT_LE(*std::max_element(r.saccades.begin(), r.saccades.end()), 0.15);
}

TEST(GazeModel, LandsOnTheRoadOrACarMostOfTheTime) {
  for (const char* track : {"T2", "T5"}) {
    const double fps = 10;
    const GazeRun r = drive(track, 40, fps, TrafficDensity::light, true);
    long on = 0, valid = 0;
    for (const auto& g : r.gaze) {
      if (!g.valid) continue;
      const auto frame = static_cast<std::size_t>(std::min<long>(std::lround(std::floor(g.t * fps)), static_cast<long>(r.labels.size()) - 1));
      const cv::Mat& lab = r.labels[frame];
      const int x = std::clamp(static_cast<int>(g.x * lab.cols), 0, lab.cols - 1);
      const int y = std::clamp(static_cast<int>(g.y * lab.rows), 0, lab.rows - 1);
      // Within one pixel of a road, marking or car pixel.
      bool hit = false;
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dx = -1; dx <= 1 && !hit; ++dx) {
          const int c = lab.at<std::uint8_t>(std::clamp(y + dy, 0, lab.rows - 1), std::clamp(x + dx, 0, lab.cols - 1));
          hit = c == static_cast<int>(PixelClass::road) || c == static_cast<int>(PixelClass::marking) ||
                c == static_cast<int>(PixelClass::car);
        }
      on += hit ? 1 : 0;
      ++valid;
    }
    EXPECT_GT(static_cast<double>(on) / static_cast<double>(valid), 0.75) << track;
    // And near the horizon, where the far and tangent points are: mostly within the crop band.
    long band = 0;
    for (const auto& g : r.gaze) band += (g.valid && g.y > 0.25 && g.y < 0.6) ? 1 : 0;
    EXPECT_GT(static_cast<double>(band) / static_cast<double>(valid), 0.85) << track;
  }
}

TEST(GazeModel, FollowsTheCurvesAheadOfTheSteering) {
  // On the curvy track, the gaze's horizontal position (0.5 s mean) correlates with the steering.
  const double fps = 20;
  const GazeRun r = drive("T5", 180, fps, TrafficDensity::none, false);
  std::vector<double> gx, st;
  for (const auto& f : r.frames) {
    double sum = 0;
    int n = 0;
    for (long k = std::max(0L, std::lround(f.row.t * 60) - 30); k < std::lround(f.row.t * 60) && k < static_cast<long>(r.gaze.size()); ++k)
      if (r.gaze[static_cast<std::size_t>(k)].valid) {
        sum += r.gaze[static_cast<std::size_t>(k)].x;
        ++n;
      }
    if (n < 5) continue;
    gx.push_back(sum / n);
    st.push_back(f.row.steering);
  }
  const double n = static_cast<double>(gx.size());
  double mx = 0, ms = 0;
  for (std::size_t i = 0; i < gx.size(); ++i) { mx += gx[i]; ms += st[i]; }
  mx /= n;
  ms /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < gx.size(); ++i) {
    sxy += (gx[i] - mx) * (st[i] - ms);
    sxx += (gx[i] - mx) * (gx[i] - mx);
    syy += (st[i] - ms) * (st[i] - ms);
  }
  EXPECT_GT(sxy / std::sqrt(sxx * syy), 0.6);
}

TEST(GazeModel, TangentPointSitsOnTheInsideOfACurve) {
  // Find a right and a left curve on T5 and compare where the tangent point appears.
  ScenarioConfig c;
  c.track = "T5";
  c.traffic = TrafficDensity::none;
  c.road_length = 4000;
  Scenario probe(c);
  double right_s = -1, left_s = -1;
  for (double s = 100; s < 3500 && (right_s < 0 || left_s < 0); s += 5) {
    const double k = probe.road().curvature(s + 40);
    if (k > 1.0 / 400 && right_s < 0) right_s = s;
    if (k < -1.0 / 400 && left_s < 0) left_s = s;
  }
  ASSERT_GT(right_s, 0);
  ASSERT_GT(left_s, 0);
  for (double start : {right_s, left_s}) {
    c.start_s = start;
    Scenario sc(c);
    double x, y;
    ASSERT_TRUE(GazeModel::tangent_point(sc, 1, x, y)) << start;
    if (start == right_s) EXPECT_GT(x, 0.55);
    else EXPECT_LT(x, 0.45);
    EXPECT_GT(y, 0.37);  // on the ground, below the horizon
    EXPECT_LT(y, 0.55);
  }
  // On a long straight there is none.
  c.track = "T4";
  c.road_length = 8000;
  Scenario t4(c);
  double straight = -1;
  for (double s = 0; s < 7000 && straight < 0; s += 10) {
    bool flat = true;
    for (double d = 0; d < 220 && flat; d += 2) flat = t4.road().curvature(s + d) == 0;
    if (flat) straight = s;
  }
  ASSERT_GT(straight, 0);
  c.start_s = straight;
  Scenario sc(c);
  double x, y;
  EXPECT_FALSE(GazeModel::tangent_point(sc, 1, x, y));
}
