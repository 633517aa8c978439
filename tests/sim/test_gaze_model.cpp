// The simulated eye tracker: rate, losses, fixation statistics (planned, and as an I-VT filter
// detects them, against real driver gaze), where the gaze lands, and that the gaze follows the
// road's curvature (what gaze-modulated dropout exploits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/gaze/fixation_detector.hpp"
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
  // Planned fixations of a couple of hundred ms (a detector joins some: see the I-VT test below),
  // saccades of tens of ms.
  EXPECT_GT(r.fixations.size(), 150u);
  EXPECT_GT(median(r.fixations), 0.15);
  EXPECT_LT(median(r.fixations), 0.3);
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
      const auto frame = static_cast<std::size_t>(
          std::min<long>(std::lround(std::floor(g.t * fps)), static_cast<long>(r.labels.size()) - 1));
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
    std::printf("%s: %.1f%% of valid samples on the road, a marking or a car\n", track,
                100.0 * static_cast<double>(on) / static_cast<double>(valid));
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
    for (long k = std::max(0L, std::lround(f.row.t * 60) - 30);
         k < std::lround(f.row.t * 60) && k < static_cast<long>(r.gaze.size()); ++k)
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
  for (std::size_t i = 0; i < gx.size(); ++i) {
    mx += gx[i];
    ms += st[i];
  }
  mx /= n;
  ms /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < gx.size(); ++i) {
    sxy += (gx[i] - mx) * (st[i] - ms);
    sxx += (gx[i] - mx) * (gx[i] - mx);
    syy += (st[i] - ms) * (st[i] - ms);
  }
  std::printf("T5: r(gaze x, steering) = %.2f\n", sxy / std::sqrt(sxx * syy));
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
    if (start == right_s)
      EXPECT_GT(x, 0.55);
    else
      EXPECT_LT(x, 0.45);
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

TEST(GazeModel, FixatesLikeRealDriversUnderAnIvtFilter) {
  // Real driver gaze (DR(eye)VE run 01, docs/simulator.md) under the same I-VT filter: median
  // fixation 0.23 s, 2.7 fixations/s, 3.7% invalid. Every track's simulated gaze stays in the band.
  for (const char* track : {"T1", "T2", "T3", "T4", "T5"}) {
    DriveSpec spec;
    spec.track = track;
    spec.seed = 11;
    spec.seconds = 180;
    spec.fps = 10;
    const DriveLog log = simulate_drive(spec, nullptr, nullptr, {}, false);
    gd::IvtSettings ivt;
    ivt.width = spec.width;
    ivt.height = spec.height;
    const gd::FixationSummary f = gd::summarise_fixations(log.gaze, ivt);
    std::printf("%s: %ld fixations, median %.3f s, %.2f/s, %.1f%% invalid\n", track, f.fixations, f.median_s,
                f.per_second, 100 * f.invalid_share);
    EXPECT_GT(f.median_s, 0.2) << track;
    EXPECT_LT(f.median_s, 0.3) << track;
    EXPECT_GT(f.per_second, 2.3) << track;
    EXPECT_LT(f.per_second, 3.0) << track;
    EXPECT_GT(f.invalid_share, 0.04) << track;
    EXPECT_LT(f.invalid_share, 0.11) << track;
  }
}

TEST(GazeModel, SpreadsLikeRealDriverGazeInCarCoordinates) {
  // Real driver gaze in car coordinates (DR(eye)VE run 01's mean gaze map on the roof camera,
  // docs/simulator.md, "Spread"): the vertical sd is 0.41-0.59 of the horizontal (the range spans
  // the map's unknown smoothing kernel), and it reaches further below the far point (the near road)
  // than above it. The sd ratio does not depend on the camera's field of view. Every track stays
  // near the band (a curvy track widens the horizontal), all five pooled inside it; the vertical
  // stays below the eye-in-head 3.2 deg of the same recording, the horizontal above its 3.4 deg
  // minus a little (a gaze-in-car horizontal is at least the eye-in-head one, head turns add).
  double ratio_sum = 0;
  for (const char* track : {"T1", "T2", "T3", "T4", "T5"}) {
    DriveSpec spec;
    spec.track = track;
    spec.seed = 11;
    spec.seconds = 300;
    spec.fps = 10;
    const DriveLog log = simulate_drive(spec, nullptr, nullptr, {}, false);
    gd::IvtSettings ivt;
    ivt.width = spec.width;
    ivt.height = spec.height;
    const gd::FixationSummary f = gd::summarise_fixations(log.gaze, ivt);
    const double ratio = f.y_sd_deg / f.x_sd_deg;
    std::printf("%s: x sd %.2f, y sd %.2f deg (ratio %.2f), y 5/50/95%% %.2f %.2f %.2f\n", track, f.x_sd_deg,
                f.y_sd_deg, ratio, f.y_p05_deg, f.y_p50_deg, f.y_p95_deg);
    ratio_sum += ratio;
    // The near road takes its share from the road point, which stays the most looked-at target.
    long all = 0;
    for (long c : log.gaze_target_counts) all += c;
    const auto share = [&](GazeTarget t) {
      return static_cast<double>(log.gaze_target_counts[static_cast<std::size_t>(t)]) / static_cast<double>(all);
    };
    const double road_point = share(GazeTarget::tangent_point) + share(GazeTarget::far_point);
    std::printf("%s: tangent point %.0f%%, far point %.0f%%, near road %.0f%%\n", track,
                100 * share(GazeTarget::tangent_point), 100 * share(GazeTarget::far_point),
                100 * share(GazeTarget::near_road));
    for (int t = 0; t < 8; ++t) {
      if (t == static_cast<int>(GazeTarget::tangent_point) || t == static_cast<int>(GazeTarget::far_point)) continue;
      EXPECT_GT(road_point, share(static_cast<GazeTarget>(t))) << track << " " << to_string(static_cast<GazeTarget>(t));
    }
    EXPECT_GT(ratio, 0.33) << track;
    EXPECT_LT(ratio, 0.67) << track;
    EXPECT_GT(f.x_sd_deg, 2.8) << track;
    EXPECT_LT(f.x_sd_deg, 6.5) << track;
    EXPECT_GT(f.y_sd_deg, 1.3) << track;
    EXPECT_LT(f.y_sd_deg, 3.2) << track;
    EXPECT_GT(f.y_p95_deg - f.y_p50_deg, 1.3 * (f.y_p50_deg - f.y_p05_deg)) << track;  // down more than up
  }
  EXPECT_GT(ratio_sum / 5, 0.41);
  EXPECT_LT(ratio_sum / 5, 0.59);
}

TEST(GazeModel, IvtFilterSplitsAtSaccadesAndIgnoresSlowMotion) {
  // 60 Hz: 0.5 s still, a 10 deg jump over two samples, 0.4 s of 10 deg/s pursuit, a blink of
  // 0.2 s, then 0.05 s (3 samples: too short) still.
  gd::IvtSettings ivt;
  const double focal = 0.5 * ivt.width / std::tan(M_PI / 6);  // 60 deg
  const auto at = [&](double deg) { return static_cast<float>(0.5 + focal * std::tan(deg * M_PI / 180) / ivt.width); };
  std::vector<gd::GazeSample> g;
  double deg = 0;
  const auto push = [&](bool valid) { g.push_back({static_cast<double>(g.size()) / 60, at(deg), 0.4f, valid}); };
  for (int k = 0; k < 30; ++k) push(true);
  for (int k = 0; k < 2; ++k) {
    deg += 5;
    push(true);
  }
  for (int k = 0; k < 24; ++k) {
    deg += 10.0 / 60;
    push(true);
  }
  for (int k = 0; k < 12; ++k) push(false);
  for (int k = 0; k < 3; ++k) push(true);
  const std::vector<gd::Fixation> f = gd::detect_fixations(g, ivt);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].duration, 0.5, 0.02);
  EXPECT_NEAR(f[1].duration, 0.4, 0.05);
  const gd::FixationSummary s = gd::summarise_fixations(g, ivt);
  EXPECT_NEAR(s.invalid_share, 12.0 / 71, 1e-9);
  EXPECT_NEAR(s.median_s, 0.5 * (f[0].duration + f[1].duration), 1e-9);
}
