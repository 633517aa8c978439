// `gaze eval`'s core: per-track and seen/unseen means over frames, frames without gaze counted,
// a refused drive and an unreadable recorded map reported without stopping the others.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/gaze/gaze_eval.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

fixture::FixtureOptions options(const std::string& track, bool gaze, unsigned seed = 1) {
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  o.track = track;
  o.gaze = gaze;
  o.seed = seed;
  return o;
}

// The mean over a drive's frames with gaze, computed with the plain metrics (not the calculator).
std::pair<double, double> mean_vs_blob(const fs::path& dir, int w, int h, long* frames) {
  Problems p;
  Drive d = Drive::open(dir, p);
  double kl = 0, cc = 0;
  *frames = 0;
  for (long f = 0; f < d.frame_count(); ++f) {
    RealGaze g = real_gaze_map(d, f, w, h);
    if (g.map.empty()) continue;
    cv::Mat blob = center_blob(w, h);
    kl += *kl_divergence(g.map, blob).value;
    cc += *correlation_coefficient(g.map, blob).value;
    ++*frames;
  }
  return {kl / static_cast<double>(*frames), cc / static_cast<double>(*frames)};
}

struct GazeEvalDataset : ::testing::Test {
  test::TempDir tmp;
  std::optional<Dataset> ds;
  void SetUp() override {
    fixture::write_fixture_drive(tmp / "T1_01", options("T1", true));
    fixture::write_fixture_drive(tmp / "T3_01", options("T3", true, 2));
    fixture::write_fixture_drive(tmp / "T3_02", options("T3", false));  // no gaze at all
    test::write_text(tmp / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":["T3"]})");
    Problems p;
    ds.emplace(Dataset::open(tmp.path(), p));
  }
};

TEST_F(GazeEvalDataset, MeansOverFramesPerTrackAndSplit) {
  GazeEvalOptions o;
  o.stats.width = 64;
  o.stats.height = 32;
  long calls = 0, last_total = 0;
  GazeEvalResult r = evaluate_gaze(ds->drive_dirs(), &*ds, o, [&](long done, long total, const std::string&) {
    ++calls;
    EXPECT_EQ(done, calls);
    last_total = total;
  });
  EXPECT_EQ(calls, 120);
  EXPECT_EQ(last_total, 120);
  ASSERT_EQ(r.tracks.size(), 2u);
  EXPECT_EQ(r.tracks[0].name, "T1");
  EXPECT_EQ(r.tracks[0].split, TrackSplit::seen);
  EXPECT_EQ(r.tracks[1].name, "T3");
  EXPECT_EQ(r.tracks[1].split, TrackSplit::unseen);

  long f1 = 0, f3 = 0;
  auto [kl1, cc1] = mean_vs_blob(tmp / "T1_01", 64, 32, &f1);
  auto [kl3, cc3] = mean_vs_blob(tmp / "T3_01", 64, 32, &f3);
  const GazeEvalGroup& t1 = r.tracks[0].result;
  EXPECT_EQ(t1.drives, 1);
  EXPECT_EQ(t1.frames, 40);
  EXPECT_EQ(t1.frames_with_gaze, f1);
  EXPECT_EQ(t1.frames_without_gaze, 40 - f1);
  EXPECT_NEAR(*t1.blob.kl(), kl1, 1e-12);
  EXPECT_NEAR(*t1.blob.cc(), cc1, 1e-12);
  const GazeEvalGroup& t3 = r.tracks[1].result;
  EXPECT_EQ(t3.drives, 2);
  EXPECT_EQ(t3.frames, 80);
  EXPECT_EQ(t3.frames_with_gaze, f3);  // T3_02 has no gaze: all its 40 frames are skipped
  EXPECT_EQ(t3.frames_without_gaze, 80 - f3);
  EXPECT_NEAR(*t3.blob.kl(), kl3, 1e-12);
  // The splits are the tracks here; their averages are means over frames.
  EXPECT_EQ(r.seen.blob.frames, t1.blob.frames);
  EXPECT_NEAR(*r.seen.blob.kl(), kl1, 1e-12);
  EXPECT_NEAR(*r.unseen.blob.cc(), cc3, 1e-12);
  // No cache and no gaze model: the estimated row is empty, and says why.
  EXPECT_EQ(r.seen.estimated.frames + r.unseen.estimated.frames, 0);
  EXPECT_FALSE(r.seen.estimated.kl());
  ASSERT_EQ(r.estimated_notes.size(), 1u);
  EXPECT_NE(r.estimated_notes[0].find("gazedrop gaze estimate"), std::string::npos);
  EXPECT_EQ(r.drives_failed, 0);
}

TEST_F(GazeEvalDataset, SeenAverageWeighsFramesNotTracks) {
  // Two seen tracks of different lengths: the seen average is the mean over all their frames.
  fixture::FixtureOptions o = options("T2", true, 3);
  o.frames = 10;
  fixture::write_fixture_drive(tmp / "T2_01", o);
  test::write_text(tmp / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1","T2"],"unseen":["T3"]})");
  Problems p;
  Dataset d2 = Dataset::open(tmp.path(), p);
  GazeEvalResult r = evaluate_gaze(d2.drive_dirs(), &d2, {});
  ASSERT_EQ(r.tracks.size(), 3u);
  const MeanKlCc &a = r.tracks[0].result.blob, &b = r.tracks[1].result.blob;
  EXPECT_NEAR(*r.seen.blob.kl(), (a.kl_sum + b.kl_sum) / static_cast<double>(a.frames + b.frames), 1e-12);
  EXPECT_EQ(r.seen.blob.frames, a.frames + b.frames);
}

TEST_F(GazeEvalDataset, RefusedDriveAndUnreadableMapAreReportedNotFatal) {
  test::write_text(tmp / "T3_02" / "drive.json", "{ not json");
  fs::create_directories(tmp / "T1_01" / "gaze_maps");
  test::write_text(tmp / "T1_01" / "gaze_maps" / "000007.png", "not a png");
  cv::Mat rec(32, 64, CV_8UC1, cv::Scalar(0));
  rec.at<uint8_t>(10, 10) = 255;
  cv::imwrite((tmp / "T1_01" / "gaze_maps" / "000008.png").string(), rec);
  GazeEvalResult r = evaluate_gaze(ds->drive_dirs(), &*ds, {});
  EXPECT_EQ(r.drives_failed, 1);
  EXPECT_TRUE(r.problems.has_errors());
  EXPECT_NE(r.problems.str().find("drive.json"), std::string::npos) << r.problems.str();
  EXPECT_NE(r.problems.str().find("000007.png"), std::string::npos) << r.problems.str();
  EXPECT_EQ(r.tracks[0].result.frames_unreadable, 1);
  EXPECT_EQ(r.tracks[0].result.frames_with_gaze + r.tracks[0].result.frames_without_gaze, 39);
  EXPECT_EQ(r.tracks[1].result.drives, 1);
}

}  // namespace
