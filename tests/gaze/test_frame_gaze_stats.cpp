// The per-frame gaze statistics (real vs estimated, real vs blob) agree with the plain metrics, cache the
// blob per size, take estimated maps through the EstimatedGazeSource seam, and handle frames without gaze.
#include <gtest/gtest.h>

#include "core/gaze/frame_gaze_stats.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;

namespace {

// Serves a Gaussian map for even frames only, as a cache with holes would.
class EvenFramesSource : public EstimatedGazeSource {
 public:
  std::optional<cv::Mat> map(long frame) override {
    ++calls;
    if (frame % 2) return std::nullopt;
    return gaze_map_from_points({{0.55f, 0.45f, 0.0}}, 64, 32, 0.08);  // half the comparison size
  }
  bool available() const override { return true; }
  std::string description() const override { return "test source"; }
  int calls = 0;
};

TEST(FrameGazeStats, AgreesWithThePlainMetrics) {
  cv::Mat real = gaze_map_from_points({{0.4f, 0.4f, 0.0}, {0.45f, 0.42f, 0.0}}, 128, 64, 0.05);
  cv::Mat est = gaze_map_from_points({{0.5f, 0.5f, 0.0}}, 32, 16, 0.1);  // another size: resized to real's
  FrameGazeStatsCalculator calc;
  FrameGazeStats s = calc.compare(real, &est);
  ASSERT_TRUE(s.has_real);
  ASSERT_TRUE(s.vs_estimated && s.vs_blob);
  EXPECT_NEAR(s.vs_estimated->kl, *kl_divergence(real, est).value, 1e-13);
  EXPECT_NEAR(s.vs_estimated->cc, *correlation_coefficient(real, est).value, 1e-13);
  cv::Mat blob = center_blob(128, 64, 0.1);
  EXPECT_NEAR(s.vs_blob->kl, *kl_divergence(real, blob).value, 1e-13);
  EXPECT_NEAR(s.vs_blob->cc, *correlation_coefficient(real, blob).value, 1e-13);
  EXPECT_FALSE(s.vs_blob->cc_undefined);
  // The gaze is left of and above the centre: positively but not perfectly correlated with the blob.
  EXPECT_GT(s.vs_blob->cc, 0.0);
  EXPECT_LT(s.vs_blob->cc, 0.9);
  EXPECT_GT(s.vs_blob->kl, 0.1);
}

TEST(FrameGazeStats, RepeatsAndCachesTheBlobPerSize) {
  FrameGazeStatsCalculator calc;
  const double* first = calc.blob({128, 64}).data();
  EXPECT_EQ(calc.blob({128, 64}).data(), first);
  for (int w : {10, 20, 30}) calc.blob({w, w});
  EXPECT_EQ(calc.blob({128, 64}).data(), first);  // still among the 4 most recent
  cv::Mat real = gaze_map_from_points({{0.3f, 0.6f, 0.0}}, 128, 64, 0.05);
  FrameGazeStats a = calc.compare(real, nullptr), b = calc.compare(real, nullptr);
  EXPECT_EQ(a.vs_blob->kl, b.vs_blob->kl);
  EXPECT_FALSE(a.vs_estimated);
  cv::Mat empty_est;
  EXPECT_FALSE(calc.compare(real, &empty_est).vs_estimated);
}

TEST(FrameGazeStats, NoRealMapMeansNoStatistics) {
  FrameGazeStatsCalculator calc;
  cv::Mat est = center_blob(128, 64);
  FrameGazeStats s = calc.compare(cv::Mat(), &est);
  EXPECT_FALSE(s.has_real);
  EXPECT_FALSE(s.vs_blob);
  EXPECT_FALSE(s.vs_estimated);
}

TEST(FrameGazeStats, FramesOfADriveWithAnEstimatedSource) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  fixture::write_fixture_drive(tmp / "d", o);
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  FrameGazeStatsCalculator calc;
  EvenFramesSource source;
  for (long f : {4L, 5L}) {
    FrameGazeStats s = calc.frame(d, f, &source);
    ASSERT_TRUE(s.has_real) << f;
    EXPECT_GT(s.real_points, 20);
    EXPECT_FALSE(s.real_recorded);
    RealGaze g = real_gaze_map(d, f, 128, 64);
    EXPECT_NEAR(s.vs_blob->kl, *kl_divergence(g.map, center_blob(128, 64)).value, 1e-13);
    EXPECT_EQ(s.vs_estimated.has_value(), f % 2 == 0) << f;
    if (s.vs_estimated) {
      EXPECT_NEAR(s.vs_estimated->cc, *correlation_coefficient(g.map, *source.map(f)).value, 1e-13);
    }
  }
  NoEstimatedGaze none("nothing cached");
  EXPECT_FALSE(calc.frame(d, 4, &none).vs_estimated);
}

TEST(FrameGazeStats, DriveWithoutGaze) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  o.gaze = false;
  fixture::write_fixture_drive(tmp / "d", o);
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  FrameGazeStatsCalculator calc;
  EvenFramesSource source;
  FrameGazeStats s = calc.frame(d, 3, &source);
  EXPECT_FALSE(s.has_real);
  EXPECT_FALSE(s.vs_blob);
  EXPECT_EQ(source.calls, 0);  // no real map: the estimate is not even fetched
}

TEST(EstimatedGaze, WithoutACacheOrAUsableModelThereAreNoEstimates) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  fixture::write_fixture_drive(tmp / "d", o);
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  auto src = open_estimated_gaze(d, std::nullopt);
  EXPECT_FALSE(src->available());
  EXPECT_FALSE(src->map(0));
  auto with_model = open_estimated_gaze(d, std::filesystem::path("m.gdm"));
  EXPECT_NE(with_model->description().find("m.gdm"), std::string::npos);
}

}  // namespace
