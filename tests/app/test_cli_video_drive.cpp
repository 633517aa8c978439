// A dataset of video drives goes through every command that reads frames as a PNG dataset does:
// train, eval with MC, the gaze network's train and estimate, and export (overlays, and the frames
// back as PNG, equal to the video's decoded frames).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;
using nlohmann::json;
using test::gazedrop;
using test::q;

namespace {

TEST(CliVideoDrive, TrainEvalGazeNetworkAndExportReadVideoDrives) {
  test::TempDir tmp;
  const fs::path ds = tmp / "ds";
  fixture::FixtureOptions o;
  o.kind = FrameKind::video;
  o.frames = 50;
  o.overtake = {{20, 30}};
  fixture::write_fixture_dataset(ds, o);
  ASSERT_TRUE(fs::exists(ds / "T1_01" / "video.avi"));

  auto t = gazedrop("train " + q(ds) + " --variant real --epochs 1 --batch 16 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "m.gdm") + " --mc 3 --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json ej = json::parse(e.out);
  EXPECT_TRUE(ej.dump().find("\"mae") != std::string::npos) << e.out;

  const std::string tiny = " --size 64x32 --widths 4,6,8,8,8 --batch 8 --threads 1 ";
  auto g = gazedrop("gaze train " + q(ds) + " --out " + q(tmp / "g.gdm") + tiny + "--epochs 1 --json");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  auto est = gazedrop("gaze estimate " + q(ds) + " --model " + q(tmp / "g.gdm") + " --json");
  ASSERT_EQ(est.exit_code, 0) << est.err;

  auto x = gazedrop("export " + q(ds / "T1_01") + " --out " + q(tmp / "x") + " --frames 10-14 --what overlay,frames " +
                    "--model " + q(tmp / "m.gdm"));
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_TRUE(fs::exists(tmp / "x" / "T1_01_f000012_overlay.png"));
  // The exported frames are the video's frames, decoded.
  cv::VideoCapture cap((ds / "T1_01" / "video.avi").string(), cv::CAP_FFMPEG);
  cv::Mat f;
  for (int i = 0; i <= 13; ++i) cap.read(f);
  const cv::Mat png = cv::imread((tmp / "x" / "T1_01_frames" / "000013.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(cv::norm(png, f, cv::NORM_INF), 0);
}

}  // namespace

namespace {

// A drive without images in a dataset is said once, not once per frame, and the others train.
TEST(CliFramelessDrive, TrainAndEvalSayOnceThatADriveHasNoImages) {
  test::TempDir tmp;
  const fs::path ds = tmp / "ds";
  fixture::FixtureOptions o;
  o.frames = 50;
  fixture::write_fixture_dataset(ds, o);
  fixture::FixtureOptions none = o;
  none.kind = FrameKind::none;
  none.track = "T1";
  fixture::write_fixture_drive(ds / "T1_02", none);
  auto t = gazedrop("train " + q(ds) + " --variant real --epochs 1 --batch 16 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const std::string said = "has no images (frames: none): its 50 frames are left out";
  EXPECT_NE(t.err.find(said), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find(said), t.err.rfind(said)) << "said more than once:\n" << t.err;
  EXPECT_EQ(t.err.find("(frame skipped)"), std::string::npos) << t.err;
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "m.gdm"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(e.err.find("(frame skipped)"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find(said), std::string::npos) << e.err;
}

}  // namespace
