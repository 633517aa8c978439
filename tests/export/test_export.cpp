// Exports: golden images (with a tolerance) on a small fixture, "n/a" wherever a value is missing,
// the CSV contents, the file names, and refusal to overwrite.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/export/export_job.hpp"
#include "core/export/export_tables.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// Compares with tests/data/export/<name>.png: mean absolute difference below 1 gray level and 99.5%
// of the pixels within 24 levels (antialiased text may move by a pixel between library builds).
void check_golden(const std::string& name, const cv::Mat& got) {
  fs::path path = fs::path(GAZEDROP_TESTDATA) / "export" / (name + ".png");
  if (std::getenv("GAZEDROP_UPDATE_GOLDEN")) {
    cv::imwrite(path.string(), got);
    return;
  }
  cv::Mat want = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(want.empty()) << path;
  ASSERT_EQ(want.size(), got.size()) << name;
  cv::Mat diff;
  cv::absdiff(want, got, diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  double mean = cv::mean(gray)[0];
  double far = static_cast<double>(cv::countNonZero(gray > 24)) / static_cast<double>(gray.total());
  EXPECT_LT(mean, 1.0) << name << ": the image differs from " << path
                       << " (regenerate with GAZEDROP_UPDATE_GOLDEN=1 if intended)";
  EXPECT_LT(far, 0.005) << name;
}

struct ExportTest : ::testing::Test {
  test::TempDir tmp;
  std::optional<Drive> drive;
  DriveExportContext ctx;
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 30;
    o.width = 160;
    o.height = 80;
    o.overtake = {{10, 20}};
    fixture::write_fixture_drive(tmp / "T1_01", o);
    Problems p;
    drive.emplace(Drive::open(tmp / "T1_01", p));
    ctx.drive = &*drive;
    ctx.segments = {{SegmentKind::overtake, 10, 20}, {SegmentKind::exclude, 24, 27}};
    ctx.predictions.resize(30);
    for (int i = 0; i < 25; ++i) {  // the last frames have no prediction
      FramePrediction& f = ctx.predictions[static_cast<std::size_t>(i)];
      f.deterministic = static_cast<float>(drive->frames()[static_cast<std::size_t>(i)].steering + 1.0);
      f.network = i >= 10 && i < 20 ? 1 : 0;
      f.mc_mean = f.deterministic - 0.2f;
      f.mc_var = 0.3f + 0.02f * static_cast<float>(i);
      f.mc_passes = 50;
      f.drop_rate = 0.6f;
    }
    ctx.model_name = "real.gdm";
  }
};

TEST_F(ExportTest, OverlayGolden) {
  FrameGazeStatsCalculator stats;
  OverlayData d = overlay_data(ctx, 12, stats);
  EXPECT_TRUE(d.overtake);
  EXPECT_EQ(d.network, "overtake");
  EXPECT_FALSE(d.real_gaze.empty());
  EXPECT_TRUE(d.estimated_gaze.empty());
  EXPECT_TRUE(std::isfinite(d.kl_blob));
  check_golden("overlay_f12", render_overlay(d));
}

TEST_F(ExportTest, MissingValuesAreDrawnAsNaAndNeverCrash) {
  FrameGazeStatsCalculator stats;
  OverlayData d = overlay_data(ctx, 27, stats);  // no prediction, outside segments
  EXPECT_TRUE(std::isnan(d.predicted));
  check_golden("overlay_na", render_overlay(d));
  OverlayData empty;  // nothing at all: no image, no gaze, no numbers
  cv::Mat img = render_overlay(empty);
  EXPECT_GT(img.cols, 0);
  // The n/a text is there: the header of an empty overlay differs from one with values.
  OverlayData full = overlay_data(ctx, 12, stats);
  full.image = cv::Mat();
  cv::Mat a = render_overlay(full), b = render_overlay(empty);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(cv::norm(a(cv::Rect(0, 0, a.cols, 78)), b(cv::Rect(0, 0, b.cols, 78)), cv::NORM_L1), 0);
}

TEST_F(ExportTest, TimelineGolden) {
  FrameGazeStatsCalculator stats;
  TimelineData t = timeline_data(ctx, {0, 29}, stats);
  ASSERT_EQ(t.t.size(), 30u);
  EXPECT_TRUE(std::isnan(t.predicted[27]));
  EXPECT_TRUE(std::isnan(t.kl[5]));  // no gaze network: KL of the estimate is n/a
  check_golden("timeline_0_29", render_timeline(t, {900, 600}));
}

TEST_F(ExportTest, TwoModelsAreDrawnAndNamed) {
  // Model B: 1.5 deg below A on frames 0..19, unknown after.
  ctx.compare_name = "uniform.gdm";
  ctx.compare_predictions.resize(30);
  for (int i = 0; i < 20; ++i) {
    FramePrediction& b = ctx.compare_predictions[static_cast<std::size_t>(i)];
    b = ctx.predictions[static_cast<std::size_t>(i)];
    b.deterministic -= 1.5f;
    b.mc_mean -= 1.5f;
    b.mc_var = 0.1f;
  }
  FrameGazeStatsCalculator stats;
  TimelineData t = timeline_data(ctx, {0, 29}, stats);
  ASSERT_TRUE(t.compared());
  ASSERT_EQ(t.predicted_b.size(), 30u);
  EXPECT_FLOAT_EQ(t.predicted_b[5], static_cast<float>(t.predicted[5] - 1.5));
  EXPECT_DOUBLE_EQ(t.mc_var_b[5], 0.1f);
  EXPECT_TRUE(std::isnan(t.predicted_b[22]));
  EXPECT_NE(t.title.find("A real.gdm vs B uniform.gdm"), std::string::npos) << t.title;
  cv::Mat two = render_timeline(t, {900, 600});
  check_golden("timeline_compare_0_29", two);
  // B's line is blue where one model's plot has none: count the blue pixels of the steering panel.
  TimelineData one = t;
  one.model_b.clear();
  cv::Mat single = render_timeline(one, {900, 600});
  auto blue_in_steering = [](const cv::Mat& img) {
    int n = 0;
    for (int y = 110; y < 300; ++y)
      for (int x = 110; x < img.cols - 80; ++x) n += img.at<cv::Vec3b>(y, x) == cv::Vec3b(178, 114, 0);
    return n;
  };
  EXPECT_GT(blue_in_steering(two), 100);
  EXPECT_EQ(blue_in_steering(single), 0);

  OverlayData o = overlay_data(ctx, 12, stats);
  EXPECT_EQ(o.model_b, "uniform.gdm");
  EXPECT_FLOAT_EQ(static_cast<float>(o.predicted_b), ctx.compare_predictions[12].deterministic);
  check_golden("overlay_compare_f12", render_overlay(o));
}

TEST_F(ExportTest, NiceTicks) {
  EXPECT_EQ(nice_ticks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-0.5, 0.5, 4), (std::vector<double>{-0.5, 0, 0.5}));
  EXPECT_EQ(nice_ticks(-1, 1, 10), (std::vector<double>{-1, -0.8, -0.6, -0.4, -0.2, 0, 0.2, 0.4, 0.6, 0.8, 1}));
  EXPECT_EQ(steering_strip_range(0.3), 0.5);
  EXPECT_EQ(steering_strip_range(12), 15);
}

TEST_F(ExportTest, TablesHoldTheValuesAndEmptyCellsForMissingOnes) {
  std::vector<FrameTableRow> rows = {{10, 1.0, -2.5, 1.25f, 1.0f, 0.5f, NAN, NAN},
                                     {11, 1.1, 0, NAN, NAN, NAN, 0.25, 0.75}};
  std::string csv = frames_table_csv(rows, ctx.segments);
  EXPECT_EQ(csv,
            "frame,t,steering,predicted,mc_mean,mc_var,kl,cc,segment\n"
            "10,1,-2.5,1.25,1,0.5,,,overtake\n"
            "11,1.1,0,,,,0.25,0.75,overtake\n");
  std::vector<double> t;
  for (const auto& r : drive->frames()) t.push_back(r.t);
  EXPECT_EQ(annotations_csv(ctx.segments, t, 10),
            "index,timestamp,label,duration\n10,1,overtake,1\n24,2.4,exclude,0.3\n");
}

TEST_F(ExportTest, FilesAreNamedFromTheDriveAndNotOverwritten) {
  ExportPlan plan;
  plan.ranges = {{10, 12}};
  plan.what = {ExportWhat::overlay, ExportWhat::timeline, ExportWhat::video, ExportWhat::csv};
  plan.out = tmp / "out";
  plan.scale = 1;
  auto files = run_export(ctx, plan);
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"T1_01_f000010_overlay.png", "T1_01_f000011_overlay.png",
                                             "T1_01_f000012_overlay.png", "T1_01_f000010-000012_timeline.png",
                                             "T1_01_f000010-000012_overlay.avi", "T1_01_frames.csv",
                                             "T1_01_annotations.csv"}));
  for (const auto& f : files) EXPECT_GT(fs::file_size(f), 40u) << f;
  std::string table = test::read_text(tmp / "out" / "T1_01_frames.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4);  // header + frames 10..12
  cv::VideoCapture video((tmp / "out" / "T1_01_f000010-000012_overlay.avi").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), 3);
  try {
    run_export(ctx, plan);
    FAIL() << "existing files were overwritten";
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().error_count(), 7u);
    EXPECT_NE(std::string(e.what()).find("exists already (use --force"), std::string::npos);
  }
  plan.force = true;
  EXPECT_NO_THROW(run_export(ctx, plan));
  EXPECT_FALSE(fs::exists(tmp / "T1_01" / ".gazedrop"));  // nothing written into the drive
}

}  // namespace
