// The renderer: the camera's horizon where docs/simulator.md says, road and sky where they belong,
// and tracks that differ in their scenery statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/scenario.hpp"

using namespace gd::sim;

namespace {

struct View {
  cv::Mat gray, labels;
};

View view(const char* track, double seconds = 4) {
  ScenarioConfig c;
  c.track = track;
  c.seed = 2;
  c.traffic = TrafficDensity::light;
  c.road_length = 4000;
  Scenario sc(c);
  for (int i = 0; i < static_cast<int>(seconds * 20); ++i)
    sc.step(std::atan(2.7 * sc.road().curvature(sc.ego_s() + 10)) * 180 / M_PI - 0.5 * sc.status().lane_offset);
  View v;
  sc.render(v.gray, &v.labels);
  return v;
}

double fraction(const cv::Mat& labels, PixelClass c, int row0, int row1) {
  long n = 0, total = 0;
  for (int r = row0; r < row1; ++r)
    for (int x = 0; x < labels.cols; ++x, ++total) n += labels.at<std::uint8_t>(r, x) == static_cast<int>(c) ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(total);
}

double mean_of(const cv::Mat& gray, const cv::Mat& labels, std::initializer_list<PixelClass> classes) {
  double sum = 0;
  long n = 0;
  for (int r = 0; r < gray.rows; ++r)
    for (int x = 0; x < gray.cols; ++x) {
      const int c = labels.at<std::uint8_t>(r, x);
      for (PixelClass k : classes)
        if (c == static_cast<int>(k)) {
          sum += gray.at<std::uint8_t>(r, x);
          ++n;
        }
    }
  return n ? sum / static_cast<double>(n) : -1;
}

}  // namespace

TEST(Renderer, HorizonRoadAndSkyWhereTheCameraPutsThem) {
  const View v = view("T4", 1);  // T4 starts straight
  ASSERT_EQ(v.gray.size(), cv::Size(320, 160));
  // Row 59.2 is the horizon: above it sky (or skyline/objects), below it ground and road.
  EXPECT_EQ(fraction(v.labels, PixelClass::road, 0, 58), 0);
  EXPECT_EQ(fraction(v.labels, PixelClass::ground, 0, 58), 0);
  EXPECT_GT(fraction(v.labels, PixelClass::sky, 0, 50), 0.8);
  EXPECT_EQ(fraction(v.labels, PixelClass::sky, 61, 160), 0);
  // The road fills the bottom of the view, with its markings.
  EXPECT_GT(fraction(v.labels, PixelClass::road, 120, 160), 0.8);
  EXPECT_GT(fraction(v.labels, PixelClass::marking, 80, 160), 0.01);
  // The crop band [0.25 H, 0.95 H] holds both the horizon and road.
  EXPECT_GT(fraction(v.labels, PixelClass::sky, 40, 58), 0.3);
  EXPECT_GT(fraction(v.labels, PixelClass::road, 61, 152), 0.3);
}

TEST(Renderer, TracksDifferInScenery) {
  const View t1 = view("T1"), t3 = view("T3"), t4 = view("T4"), t5 = view("T5");
  // Lighting: the dusk city is far darker than the bright desert, in sky and on the ground.
  const double sky1 = mean_of(t1.gray, t1.labels, {PixelClass::sky});
  const double sky3 = mean_of(t3.gray, t3.labels, {PixelClass::sky});
  const double ground1 = mean_of(t1.gray, t1.labels, {PixelClass::ground});
  const double ground4 = mean_of(t4.gray, t4.labels, {PixelClass::ground});
  EXPECT_GT(sky1 - sky3, 60);
  EXPECT_GT(ground4 - ground1, 30);
  // Scenery: the city's buildings and the forest's trees fill much more of the upper view than the
  // desert's rocks and poles.
  const double objects3 = fraction(t3.labels, PixelClass::object, 0, 80);
  const double objects4 = fraction(t4.labels, PixelClass::object, 0, 80);
  const double objects5 = fraction(t5.labels, PixelClass::object, 0, 80);
  EXPECT_GT(objects3, 5 * objects4);
  EXPECT_GT(objects5, 5 * objects4);
  // And the images differ as images: mean absolute difference of the upper halves.
  EXPECT_GT(cv::norm(t1.gray.rowRange(0, 80), t5.gray.rowRange(0, 80), cv::NORM_L1) / (80.0 * 320), 15);
}

TEST(Renderer, TrafficAheadIsDrawnAndLabelled) {
  ScenarioConfig c;
  c.track = "T4";
  c.traffic = TrafficDensity::none;
  Scenario sc(c);
  cv::Mat gray, labels;
  sc.render(gray, &labels);
  EXPECT_EQ(fraction(labels, PixelClass::car, 0, 160), 0);
  sc.traffic().add_car(1, sc.ego_s() + 25, 20);
  sc.render(gray, &labels);
  const double car = fraction(labels, PixelClass::car, 0, 160);
  EXPECT_GT(car, 0.004);  // 1.8 m wide at 25 m: about 20 x 16 px
  EXPECT_LT(car, 0.02);
  // The car sits in the middle of the view, around the horizon.
  long n = 0;
  double mx = 0, my = 0;
  for (int r = 0; r < 160; ++r)
    for (int x = 0; x < 320; ++x)
      if (labels.at<std::uint8_t>(r, x) == static_cast<int>(PixelClass::car)) {
        mx += x;
        my += r;
        ++n;
      }
  EXPECT_NEAR(mx / n, 160, 8);
  EXPECT_GT(my / n, 50);
  EXPECT_LT(my / n, 80);
}
