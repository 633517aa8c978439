// `gazedrop gaze compare` and `gazedrop gaze eval` as a user runs them: output format, values equal to
// the library's, bad input with file and line, read-only datasets, usage errors.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/gaze/gaze_eval.hpp"
#include "core/gaze/saliency_metrics.hpp"
#include "core/util/format.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;
using test::q;

struct CompareFiles : ::testing::Test {
  test::TempDir tmp;
  cv::Mat real, est;
  void SetUp() override {
    cv::Mat r = gaze_map_from_points({{0.4f, 0.4f, 0.0}}, 96, 48, 0.05);
    cv::Mat e = gaze_map_from_points({{0.5f, 0.45f, 0.0}}, 48, 24, 0.08);
    double mr, me;
    cv::minMaxLoc(r, nullptr, &mr);
    cv::minMaxLoc(e, nullptr, &me);
    r.convertTo(real, CV_8U, 255 / mr);    // 8-bit gray
    e.convertTo(est, CV_16U, 65535 / me);  // 16-bit, written as colour below
    cv::imwrite((tmp / "real.png").string(), real);
    cv::Mat est_bgr;
    cv::merge(std::vector<cv::Mat>{est, est, est}, est_bgr);
    cv::imwrite((tmp / "est.png").string(), est_bgr);
    test::write_text(tmp / "points.csv", "x,y\n0.4,0.4\n0.41,0.42\n");
  }
};

TEST_F(CompareFiles, PrintsOneLinePerMetricWithNaWithoutPoints) {
  auto r = gazedrop("gaze compare " + q(tmp / "real.png") + " " + q(tmp / "est.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  SaliencyScores s = saliency_scores(real, est, nullptr);
  const std::string want = "kl " + fixed(*s.kl.value, 6) + "\ncc " + fixed(*s.cc.value, 6) + "\nnss n/a\nsim " +
                           fixed(*s.sim.value, 6) + "\nauc_judd n/a\n";
  EXPECT_EQ(r.out, want);
}

TEST_F(CompareFiles, JsonWithPointsMatchesTheLibrary) {
  auto r = gazedrop("gaze compare --json --points " + q(tmp / "points.csv") + " " + q(tmp / "real.png") + " " +
                    q(tmp / "est.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  FixationMap f = fixation_map(std::vector<NormalisedPoint>{{0.4, 0.4}, {0.41, 0.42}}, 96, 48);
  SaliencyScores s = saliency_scores(real, est, &f);
  EXPECT_NEAR(j["kl"].get<double>(), *s.kl.value, 1e-12);
  EXPECT_NEAR(j["cc"].get<double>(), *s.cc.value, 1e-12);
  EXPECT_NEAR(j["nss"].get<double>(), *s.nss.value, 1e-12);
  EXPECT_NEAR(j["sim"].get<double>(), *s.sim.value, 1e-12);
  EXPECT_NEAR(j["auc_judd"].get<double>(), *s.auc_judd.value, 1e-12);
  EXPECT_GT(j["nss"].get<double>(), 1.0);  // the points sit on the real peak, near the estimate's
  EXPECT_EQ(j["size"]["width"], 96);
  EXPECT_EQ(j["estimated_size"]["width"], 48);
  EXPECT_EQ(j["points"], 2);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(CompareFiles, ConstantMapWarnsOnStderrAndStillSucceeds) {
  cv::imwrite((tmp / "flat.png").string(), cv::Mat(10, 10, CV_8UC1, cv::Scalar(9)));
  auto r = gazedrop("gaze compare " + q(tmp / "real.png") + " " + q(tmp / "flat.png"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("cc 0.000000\n"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: cc: estimated map (" + (tmp / "flat.png").string() + ") is constant"),
            std::string::npos)
      << r.err;
}

TEST_F(CompareFiles, BadInputExitsOneWithFileAndLine) {
  test::write_text(tmp / "bad.csv", "0.5,0.5\n0.5,oops\n");
  auto r =
      gazedrop("gaze compare --points " + q(tmp / "bad.csv") + " " + q(tmp / "real.png") + " " + q(tmp / "est.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("bad.csv:2: y: expected a normalised coordinate in [0,1], found 'oops'"), std::string::npos)
      << r.err;
  std::string png = test::read_text(tmp / "est.png");
  test::write_text(tmp / "cut.png", png.substr(0, png.size() - 20));
  auto c = gazedrop("gaze compare " + q(tmp / "real.png") + " " + q(tmp / "cut.png"));
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("cut.png: expected an 8- or 16-bit PNG, found a truncated PNG"), std::string::npos) << c.err;
  EXPECT_EQ(gazedrop("gaze compare " + q(tmp / "real.png") + " " + q(tmp / "missing.png")).exit_code, 1);
  EXPECT_EQ(gazedrop("gaze compare " + q(tmp / "real.png")).exit_code, 2);
  EXPECT_EQ(gazedrop("gaze").exit_code, 2);
  auto h = gazedrop("gaze compare --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--points"), std::string::npos);
}

// A real gaze map: DR(eye)VE run 01's mean fixation map (1920x1080, 8-bit), from ../shared/realdata.
TEST(CompareRealData, DreyeveMeanGazeMapAgainstItselfAndTheCentreBlob) {
  const fs::path gt = fs::path(GAZEDROP_SOURCE_DIR) / ".." / "shared" / "realdata" / "dreyeve" / "01" / "mean_gt.png";
  if (!fs::exists(gt)) GTEST_SKIP() << "no " << gt << " (../shared/realdata is absent)";
  test::TempDir tmp;
  auto self = gazedrop("gaze compare --json " + q(gt) + " " + q(gt));
  ASSERT_EQ(self.exit_code, 0) << self.err;
  auto j = nlohmann::json::parse(self.out);
  EXPECT_NEAR(j["kl"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["cc"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["sim"].get<double>(), 1.0, 1e-12);
  // The blob at a quarter of the size, as an estimate would come: resized to 1920x1080 by the command.
  cv::Mat blob = center_blob(480, 270), blob16;
  double mx;
  cv::minMaxLoc(blob, nullptr, &mx);
  blob.convertTo(blob16, CV_16U, 65535 / mx);
  cv::imwrite((tmp / "blob.png").string(), blob16);
  auto r = gazedrop("gaze compare --json " + q(gt) + " " + q(tmp / "blob.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto b = nlohmann::json::parse(r.out);
  EXPECT_EQ(b["size"]["width"], 1920);
  // A driver's mean gaze is centre-biased but sits above the centre (the horizon): related, not equal.
  EXPECT_GT(b["cc"].get<double>(), 0.3);
  EXPECT_LT(b["cc"].get<double>(), 0.95);
  SaliencyScores s = saliency_scores(cv::imread(gt.string(), cv::IMREAD_GRAYSCALE), blob16, nullptr);
  EXPECT_NEAR(b["kl"].get<double>(), *s.kl.value, 1e-9);
  EXPECT_NEAR(b["cc"].get<double>(), *s.cc.value, 1e-12);
}

struct EvalDataset : ::testing::Test {
  test::TempDir tmp;
  fs::path ds;
  void SetUp() override {
    ds = tmp / "ds";
    fixture::FixtureOptions o;
    o.kind = FrameKind::none;
    fixture::write_fixture_dataset(ds, o, 5);
  }
};

TEST_F(EvalDataset, TableAndJsonAgreeWithTheLibrary) {
  Problems p;
  Dataset d = Dataset::open(ds, p);
  GazeEvalResult want = evaluate_gaze(d.drive_dirs(), &d, {});
  auto j = gazedrop("gaze eval --json " + q(ds));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  auto o = nlohmann::json::parse(j.out);
  EXPECT_EQ(o["size"]["width"], 128);
  EXPECT_EQ(o["size"]["height"], 64);
  EXPECT_EQ(o["tracks"]["T1"]["split"], "seen");
  EXPECT_EQ(o["tracks"]["T3"]["split"], "unseen");
  EXPECT_NEAR(o["tracks"]["T1"]["blob"]["kl"].get<double>(), *want.tracks[0].result.blob.kl(), 1e-12);
  EXPECT_NEAR(o["unseen"]["blob"]["cc"].get<double>(), *want.unseen.blob.cc(), 1e-12);
  EXPECT_EQ(o["seen"]["frames_with_gaze"], want.seen.frames_with_gaze);
  EXPECT_TRUE(o["tracks"]["T1"]["estimated"]["kl"].is_null());

  auto t = gazedrop("gaze eval " + q(ds));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("T1 (seen)         T3 (unseen)       seen average      unseen average"), std::string::npos)
      << t.out;
  std::ostringstream blob_row;
  blob_row << "centre blob           " << fixed(*want.tracks[0].result.blob.kl(), 3);
  EXPECT_NE(t.out.find(blob_row.str()), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("estimated             n/a      n/a"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("means over frames"), std::string::npos) << t.out;
}

TEST_F(EvalDataset, ReadOnlyDatasetIsNeverWritten) {
  std::vector<std::string> before;
  for (auto& e : fs::recursive_directory_iterator(ds)) before.push_back(e.path().string());
  for (auto& e : fs::recursive_directory_iterator(ds)) ::chmod(e.path().c_str(), e.is_directory() ? 0555 : 0444);
  ::chmod(ds.c_str(), 0555);
  auto r = gazedrop("gaze eval " + q(ds));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> after;
  for (auto& e : fs::recursive_directory_iterator(ds)) after.push_back(e.path().string());
  EXPECT_EQ(before, after);
  ::chmod(ds.c_str(), 0755);
  for (auto& e : fs::recursive_directory_iterator(ds)) ::chmod(e.path().c_str(), e.is_directory() ? 0755 : 0644);
}

TEST_F(EvalDataset, OptionsSizeModelAndSingleDrive) {
  auto s = gazedrop("gaze eval --json --size 64x32 " + q(ds));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(nlohmann::json::parse(s.out)["size"]["width"], 64);
  EXPECT_EQ(gazedrop("gaze eval --size 64 " + q(ds)).exit_code, 2);
  EXPECT_EQ(gazedrop("gaze eval --size 0x10 " + q(ds)).exit_code, 2);
  auto missing = gazedrop("gaze eval --gaze-model " + q(tmp / "nope.gdm") + " " + q(ds));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.gdm"), std::string::npos) << missing.err;
  test::write_text(tmp / "g.gdm", "not a gaze model");
  auto bad = gazedrop("gaze eval --gaze-model " + q(tmp / "g.gdm") + " " + q(ds));
  // A model the user named that cannot be used is an error naming the file and the reason.
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_NE(bad.err.find((tmp / "g.gdm").string() + ": --gaze-model: cannot be used as a gaze model: "),
            std::string::npos)
      << bad.err;
  EXPECT_TRUE(bad.out.empty()) << bad.out;
  auto one = gazedrop("gaze eval --json " + q(ds / "T3_01"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  auto o = nlohmann::json::parse(one.out);
  EXPECT_EQ(o["tracks"].size(), 1u);
  EXPECT_EQ(o["tracks"]["T3"]["split"], "unseen");  // the split comes from the enclosing dataset
  EXPECT_EQ(gazedrop("gaze eval " + q(tmp / "nothing")).exit_code, 1);
}

TEST_F(EvalDataset, BrokenDriveExitsOneButReportsTheRest) {
  test::write_text(ds / "T3_01" / "frames.csv", "frame,t,steering,speed,overtake_button\n0,x,0,0,0\n");
  auto r = gazedrop("gaze eval --json " + q(ds));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("frames.csv:2: t:"), std::string::npos) << r.err;
  auto o = nlohmann::json::parse(r.out);
  EXPECT_EQ(o["drives_failed"], 1);
  EXPECT_EQ(o["tracks"]["T1"]["frames"], 40);
}

}  // namespace
