// Dataset construction: the split by labels, exclusion, validation by the documented rule, crop
// alignment of image and gaze map, and determinism of the prepared inputs and augmentation.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input/augment.hpp"
#include "core/input/frame_set.hpp"
#include "core/nn/input_spec.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
using nn::DropoutVariant;
using nn::InputSpec;
namespace fs = std::filesystem;

namespace {

cv::Point argmax(const cv::Mat& m) {
  cv::Point p;
  cv::minMaxLoc(m, nullptr, nullptr, nullptr, &p);
  return p;
}

TEST(InputSpec, ImageAndGazeMapGoThroughTheSameCrop) {
  InputSpec spec;
  // A dark 320x160 frame with one bright spot, and a gaze map peaked at the same place.
  for (cv::Point2f at : {cv::Point2f(0.3f, 0.5f), cv::Point2f(0.8f, 0.3f), cv::Point2f(0.5f, 0.9f)}) {
    cv::Mat frame(160, 320, CV_8UC1, cv::Scalar(10));
    cv::circle(frame, {static_cast<int>(at.x * 320), static_cast<int>(at.y * 160)}, 3, cv::Scalar(250), -1);
    cv::Mat img = nn::prepare_image(frame, spec);
    ASSERT_EQ(img.size(), cv::Size(200, 66));
    cv::Mat map = nn::crop_map(gaze_map_from_points({{at.x, at.y, 0.0}}, 200, 100, 0.01), spec);
    ASSERT_EQ(map.size(), cv::Size(100, 33));
    cv::Point pi = argmax(img), pm = argmax(map);
    // Same place in fractions of the crop (within a pixel of the coarser grid).
    EXPECT_NEAR((pi.x + 0.5) / 200.0, (pm.x + 0.5) / 100.0, 1.5 / 100) << at;
    EXPECT_NEAR((pi.y + 0.5) / 66.0, (pm.y + 0.5) / 33.0, 1.5 / 33) << at;
    // And where the documented band puts it: y' = (y - 0.25) / 0.7.
    EXPECT_NEAR((pm.y + 0.5) / 33.0, (at.y - 0.25) / 0.7, 1.5 / 33) << at;
  }
}

TEST(InputSpec, NormalisationHasZeroMeanAndUnitRange) {
  std::vector<std::uint8_t> p = {0, 255, 100, 155};
  std::vector<float> out(4);
  normalise_pixels(p.data(), 4, InputSpec{}, out.data());
  EXPECT_NEAR(out[0] + out[1] + out[2] + out[3], 0.f, 1e-6);
  EXPECT_NEAR(out[1] - out[0], 1.f, 1e-6);
}

struct FrameSetTest : ::testing::Test {
  test::TempDir tmp;
  std::vector<std::unique_ptr<Drive>> drives;
  std::vector<DriveInput> inputs;
  void add(const std::string& name, const std::string& track, TrackSplit split, Segments segs, long frames = 40) {
    fixture::FixtureOptions o;
    o.track = track;
    o.frames = frames;
    fixture::write_fixture_drive(tmp / name, o);
    Problems p;
    drives.push_back(std::make_unique<Drive>(Drive::open(tmp / name, p)));
    inputs.push_back({drives.back().get(), std::move(segs), split});
  }
};

TEST_F(FrameSetTest, SplitByLabelsExclusionAndTheValidationRule) {
  add("T1_01", "T1", TrackSplit::seen, {{SegmentKind::overtake, 10, 20}, {SegmentKind::exclude, 30, 35}});
  add("T1_02", "T1", TrackSplit::seen, {});
  add("T2_01", "T2", TrackSplit::seen, {{SegmentKind::overtake, 0, 5}});
  add("T3_01", "T3", TrackSplit::unseen, {});
  auto refs = enumerate_frames(inputs);
  auto count = [&](int drive, SampleSplit s, NetworkKind n) {
    return std::count_if(refs.begin(), refs.end(),
                         [&](const FrameRef& r) { return r.drive == drive && r.split == s && r.network == n; });
  };
  // T1 has two trials: T1_01 trains (minus 5 excluded), T1_02 is held out.
  EXPECT_EQ(count(0, SampleSplit::train, NetworkKind::overtake), 10);
  EXPECT_EQ(count(0, SampleSplit::train, NetworkKind::follow), 25);
  EXPECT_EQ(count(0, SampleSplit::val, NetworkKind::follow), 0);
  EXPECT_EQ(count(1, SampleSplit::val, NetworkKind::follow), 40);
  // T2 has one drive: its last 15% (6 of 40 frames) validate.
  EXPECT_EQ(count(2, SampleSplit::val, NetworkKind::follow), 6);
  EXPECT_EQ(count(2, SampleSplit::train, NetworkKind::follow), 29);
  EXPECT_EQ(count(2, SampleSplit::train, NetworkKind::overtake), 5);
  // Unseen tracks test.
  EXPECT_EQ(count(3, SampleSplit::test, NetworkKind::follow), 40);
  for (const auto& r : refs) EXPECT_FALSE(r.drive == 0 && r.frame >= 30 && r.frame < 35) << "excluded frame used";
  EXPECT_EQ(excluded_frame_count(inputs), 5);
  EXPECT_FLOAT_EQ(refs[3].steering, static_cast<float>(drives[0]->frames()[3].steering));
}

// Aggregated drives (DAgger's recordings) only train: they neither become the held-out drive of
// their track, though their names sort last, nor take a single drive's validation share.
TEST_F(FrameSetTest, AggregatedDrivesOnlyTrain) {
  add("T1_01", "T1", TrackSplit::seen, {});
  add("T1_02", "T1", TrackSplit::seen, {});
  add("T2_01", "T2", TrackSplit::seen, {});
  add("T1_e01", "T1", TrackSplit::seen, {{SegmentKind::exclude, 0, 4}});
  add("T2_e01", "T2", TrackSplit::seen, {});
  inputs[3].train_only = inputs[4].train_only = true;
  auto refs = enumerate_frames(inputs);
  auto count = [&](int drive, SampleSplit s) {
    return std::count_if(refs.begin(), refs.end(), [&](const FrameRef& r) { return r.drive == drive && r.split == s; });
  };
  EXPECT_EQ(count(1, SampleSplit::val), 40);  // T1_02 is still T1's held-out drive
  EXPECT_EQ(count(0, SampleSplit::val), 0);
  EXPECT_EQ(count(2, SampleSplit::val), 6);     // T2_01 alone still validates on its last 15%
  EXPECT_EQ(count(3, SampleSplit::train), 36);  // all but the excluded frames
  EXPECT_EQ(count(4, SampleSplit::train), 40);
  EXPECT_EQ(count(3, SampleSplit::val) + count(4, SampleSplit::val), 0);
}

TEST_F(FrameSetTest, PreparedFramesAreDeterministicAndSkipBrokenImages) {
  add("T1_01", "T1", TrackSplit::seen, {});
  test::write_text(tmp / "T1_01" / "frames" / "000007.png", "broken");
  auto refs = enumerate_frames(inputs);
  GazeProvider real(DropoutVariant::real, InputSpec{});
  Problems p1, p2;
  PreparedFrames a = PreparedFrames::build(inputs, refs, InputSpec{}, real, p1, nullptr, nullptr, 2);
  PreparedFrames b = PreparedFrames::build(inputs, refs, InputSpec{}, real, p2, nullptr, nullptr, 1);
  ASSERT_EQ(a.size(), 39u);
  EXPECT_NE(p1.str().find("000007.png: warning: cannot decode"), std::string::npos) << p1.str();
  EXPECT_NE(p1.str().find("frame skipped"), std::string::npos);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.refs()[i].frame, b.refs()[i].frame);
    ASSERT_TRUE(std::equal(a.image(i), a.image(i) + a.image_bytes(), b.image(i)));
    ASSERT_TRUE(std::equal(a.gaze(i), a.gaze(i) + a.map_bytes(), b.gaze(i)));
  }
  EXPECT_EQ(a.refs()[7].frame, 8);
  EXPECT_EQ(*std::max_element(a.gaze(0), a.gaze(0) + a.map_bytes()), 255);
  GazeProvider uniform(DropoutVariant::uniform, InputSpec{});
  Problems p3;
  PreparedFrames u = PreparedFrames::build(inputs, refs, InputSpec{}, uniform, p3);
  EXPECT_EQ(u.gaze(0), nullptr);
}

TEST_F(FrameSetTest, RealVariantFallsBackToTheBlobWithoutGazeAndCountsIt) {
  fixture::FixtureOptions o;
  o.gaze = false;
  o.frames = 12;
  fixture::write_fixture_drive(tmp / "nogaze", o);
  Problems p;
  drives.push_back(std::make_unique<Drive>(Drive::open(tmp / "nogaze", p)));
  std::vector<DriveInput> in = {{drives.back().get(), {}, TrackSplit::seen}};
  GazeProvider real(DropoutVariant::real, InputSpec{});
  PreparedFrames f = PreparedFrames::build(in, enumerate_frames(in), InputSpec{}, real, p);
  EXPECT_EQ(f.fallback_count(), 12);
  GazeProvider estimated(DropoutVariant::estimated, InputSpec{});
  EXPECT_THROW(estimated.for_frame(*drives.back(), 0), InputError);
}

TEST(Augment, DeterministicPerSampleAndIdentityIsNormalisation) {
  AugmentRanges r;
  AugmentParams a = draw_augment(r, 7, 3, 11), b = draw_augment(r, 7, 3, 11), c = draw_augment(r, 7, 4, 11);
  EXPECT_EQ(a.contrast, b.contrast);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_NE(a.brightness, c.brightness);
  EXPECT_GE(a.contrast, 0.7f);
  EXPECT_LE(a.contrast, 1.3f);
  std::vector<std::uint8_t> px(1000);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>((i * 37) % 256);
  std::vector<float> x(1000), y(1000), scratch(1000);
  augment_into(px.data(), px.size(), AugmentParams{}, InputSpec{}, scratch.data(), x.data());
  normalise_pixels(px.data(), px.size(), InputSpec{}, y.data());
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_NEAR(x[i], y[i], 1e-5);
  // Brightness shifts before the clamp, gamma bends: both change the image but keep zero mean.
  augment_into(px.data(), px.size(), {1.2f, 0.1f, 0.8f}, InputSpec{}, scratch.data(), x.data());
  double sum = 0;
  for (float v : x) sum += v;
  EXPECT_NEAR(sum / 1000, 0.0, 1e-6);
}

}  // namespace
