// The overlay's gaze trail: as drawn sample by sample, at a cost bounded whatever the window holds.
#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/export/gaze_trail.hpp"
#include "tests/support/time_scale.hpp"

namespace gd {
namespace {

// The trail as it was drawn before, one blended dot per sample: the reference for what it looks like.
void draw_each_sample(cv::Mat& img, const std::vector<GazePoint>& trail, double t, double window, int scale) {
  for (const GazePoint& p : trail) {
    double age = std::clamp((t - p.t) / window, 0.0, 1.0);
    cv::Point c(static_cast<int>(p.x * img.cols), static_cast<int>(p.y * img.rows));
    int r = std::max(2, static_cast<int>(std::lround((1.0 + 1.5 * (1 - age)) * scale)));
    cv::Rect box = cv::Rect(c.x - r - 2, c.y - r - 2, 2 * r + 5, 2 * r + 5) & cv::Rect(0, 0, img.cols, img.rows);
    if (box.empty()) continue;
    cv::Mat roi = img(box), layer = roi.clone();
    cv::circle(layer, c - box.tl(), r, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    double alpha = 0.25 + 0.6 * (1 - age);
    cv::addWeighted(layer, alpha, roi, 1 - alpha, 0, roi);
  }
}

cv::Mat background() {
  cv::Mat img(160, 320, CV_8UC3);
  cv::RNG rng(7);  // the same background every call
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(120));
  return img;
}

// CPU time of this thread: on a busy machine the wall clock would measure the other processes too.
double seconds_of(const std::function<void()>& f) {
  auto now = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double t0 = now();
  f();
  return now() - t0;
}

TEST(GazeTrail, SamplesOnTheSameDotLookAsWhenDrawnOneByOne) {
  // A fixation: 300 samples over 0.5 s on a few pixels, then a saccade.
  std::vector<GazePoint> trail;
  for (int i = 0; i < 300; ++i) trail.push_back({0.4f + 0.003f * static_cast<float>(i % 3), 0.5f, 4.5 + i * 0.001});
  for (int i = 0; i < 20; ++i) trail.push_back({0.4f + 0.02f * static_cast<float>(i), 0.3f, 4.8 + i * 0.01});
  cv::Mat want = background(), got = want.clone();
  draw_each_sample(want, trail, 5.0, 0.5, 1);
  draw_gaze_trail(got, trail, 5.0, 0.5, 1);
  cv::Mat diff;
  cv::absdiff(want, got, diff);
  // The ring of the newest sample is drawn only here; away from it the images agree.
  const cv::Point c(static_cast<int>(trail.back().x * 320), static_cast<int>(trail.back().y * 160));
  diff(cv::Rect(c.x - 8, c.y - 8, 17, 17) & cv::Rect(0, 0, 320, 160)).setTo(0);
  double worst = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
  EXPECT_LT(cv::mean(diff)[0], 0.05);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  EXPECT_LE(cv::countNonZero(gray > 2), 40) << "of " << gray.total() << " pixels";
  EXPECT_LE(cv::countNonZero(gray > 8), 8) << "only a few antialiased edge pixels may differ more";
  EXPECT_LE(worst, 32);
  EXPECT_GT(cv::norm(got, background(), cv::NORM_L1), 0) << "nothing drawn";
}

// 200,000 samples at one timestamp (a hostile gaze.csv) took 0.5 s per overlay frame.
TEST(GazeTrail, ManySamplesInTheWindowDrawFast) {
  std::vector<GazePoint> same, spread;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 200000; ++i) {
    same.push_back({0.3f + 0.4f * static_cast<float>(i % 2), 0.5f, 5.0});
    spread.push_back({u(rng), u(rng), 4.5 + i * 2.5e-6});
  }
  for (const auto* trail : {&same, &spread}) {
    cv::Mat img = background();
    const double s = seconds_of([&] { draw_gaze_trail(img, *trail, 5.0, 0.5, 3); });
    EXPECT_LT(s, test::budget(0.1)) << trail->size() << " samples took " << s << " s";
    cv::Mat drawn;
    cv::absdiff(img, background(), drawn);
    EXPECT_GT(cv::countNonZero(drawn.reshape(1)), 1000) << "the trail is drawn";
  }
  // Both dots of the two-position trail are there, near white at their centres.
  cv::Mat img = background();
  draw_gaze_trail(img, same, 5.0, 0.5, 3);
  EXPECT_GT(img.at<cv::Vec3b>(80, 96)[0], 240);
  EXPECT_GT(img.at<cv::Vec3b>(80, 224)[0], 240);
}

}  // namespace
}  // namespace gd
