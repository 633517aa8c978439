// `gazedrop export` as a user runs it: the files it names exist and decode, reruns need --force,
// malformed ranges are usage errors, segments export, and the drive folder is never written.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> out;
  for (auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct ExportFixture : ::testing::Test {
  void SetUp() override { fixture::write_fixture_drive(tmp / "d"); }
  std::string drive() const { return test::shell_quote((tmp / "d").string()); }
  std::string out() const { return test::shell_quote((tmp / "out").string()); }
  test::TempDir tmp;
};

TEST_F(ExportFixture, CorruptGazeModelNamedByTheUserIsAnError) {
  // A real gaze model with one byte flipped (its CRC no longer matches), and one that is no model.
  std::string bytes = test::read_text(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "models" / "gaze.gdm");
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x55);
  test::write_text(tmp / "bad.gdm", bytes);
  test::write_text(tmp / "text.gdm", "not a gaze model");
  for (const char* name : {"bad.gdm", "text.gdm"}) {
    auto r = gazedrop("export " + drive() + " --frames 0-0 --what overlay --no-model --gaze-model " +
                      test::shell_quote((tmp / name).string()) + " --out " + out());
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find((tmp / name).string() + ": --gaze-model: cannot be used as a gaze model: "), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(tmp / "out" / "d_f000000_overlay.png")) << name;
  }
  // The intact model is used.
  auto ok =
      gazedrop("export " + drive() + " --frames 0-0 --what overlay --no-model --gaze-model " +
               test::shell_quote((fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "models" / "gaze.gdm").string()) +
               " --out " + out());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// A dataset.json that info refuses (its model leaves the dataset) is refused by export too, with the
// same message, unless --model or --no-model says where the predictions come from; it used to say
// "the dataset names none" and exit 0 without predictions.
TEST_F(ExportFixture, ARefusedDatasetJsonIsReportedAsInfoReportsIt) {
  test::write_text(tmp / "dataset.json",
                   R"({"format": "gazedrop-dataset/1", "seen": ["T1"], "unseen": [], "model": "../m.gdm"})");
  auto r = gazedrop("export " + drive() + " --frames 0-0 --what overlay --out " + out());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("dataset.json:1: model: expected a file path relative to the dataset and inside it"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
  auto no_model = gazedrop("export " + drive() + " --frames 0-0 --what overlay --no-model --out " + out());
  EXPECT_EQ(no_model.exit_code, 0) << no_model.err;
  EXPECT_NE(no_model.err.find("leaves the dataset"), std::string::npos) << no_model.err;  // still said
}

TEST_F(ExportFixture, RangeWritesDecodableOverlaysAndATimeline) {
  auto r = gazedrop("export " + drive() + " --frames 3-4 --out " + out() + " --no-model --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no model (--no-model)"), std::string::npos) << r.err;
  auto written = nlohmann::json::parse(r.out)["written"];
  std::vector<std::string> names;
  for (const auto& f : written) {
    fs::path p = f.get<std::string>();
    names.push_back(p.filename().string());
    cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << p;
    EXPECT_GT(img.cols, 64 * 3 - 1) << p;  // the frame upscaled by the default --scale 3, plus panels
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"d_f000003-000004_timeline.png", "d_f000003_overlay.png",
                                             "d_f000004_overlay.png"}));
}

TEST_F(ExportFixture, CompareDrawsASecondModelAndNeedsAFirst) {
  const std::string models = (fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "models").string();
  const std::string a = test::shell_quote(models + "/real.gdm"), b = test::shell_quote(models + "/uniform.gdm");
  auto r = gazedrop("export " + drive() + " --frames 3-4 --what timeline --mc 2 --model " + a + " --compare " + b +
                    " --out " + out());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("predicting 2 frames with real.gdm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("predicting 2 frames with uniform.gdm"), std::string::npos) << r.err;
  cv::Mat png = cv::imread((tmp / "out" / "d_f000003-000004_timeline.png").string());
  ASSERT_FALSE(png.empty());
  // No model A (the drive has no dataset), or --no-model: nothing to compare with.
  auto none = gazedrop("export " + drive() + " --frames 3-4 --compare " + b + " --out " + out() + " --force");
  EXPECT_EQ(none.exit_code, 1) << none.err;
  EXPECT_NE(none.err.find("--compare: needs a model A"), std::string::npos) << none.err;
  auto both = gazedrop("export " + drive() + " --frames 3-4 --no-model --compare " + b + " --out " + out());
  EXPECT_EQ(both.exit_code, 2) << both.err;
  auto missing =
      gazedrop("export " + drive() + " --frames 3-4 --model " + a + " --compare /nonexistent.gdm --out " + out());
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
}

TEST_F(ExportFixture, RerunNeedsForceAndTheDriveIsUntouched) {
  const auto before = listing(tmp / "d");
  ASSERT_EQ(gazedrop("export " + drive() + " --out " + out() + " --no-model").exit_code, 0);
  auto again = gazedrop("export " + drive() + " --out " + out() + " --no-model");
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("exists already"), std::string::npos) << again.err;
  EXPECT_EQ(gazedrop("export " + drive() + " --out " + out() + " --no-model --force").exit_code, 0);
  EXPECT_TRUE(fs::exists(tmp / "out" / "d_frames.csv"));
  EXPECT_TRUE(fs::exists(tmp / "out" / "d_annotations.csv"));
  EXPECT_EQ(listing(tmp / "d"), before);
}

TEST_F(ExportFixture, SegmentsExportEachSegmentOfTheKind) {
  auto r = gazedrop("export " + drive() + " --segments overtake --what timeline --out " + out() + " --no-model --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto written = nlohmann::json::parse(r.out)["written"];
  ASSERT_EQ(written.size(), 1u) << r.out;  // the fixture has one overtake segment
  EXPECT_NE(written[0].get<std::string>().find("_timeline.png"), std::string::npos);
  auto none = gazedrop("export " + drive() + " --segments exclude --out " + out() + " --no-model");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no exclude segments"), std::string::npos) << none.err;
}

TEST_F(ExportFixture, MalformedRangesAreUsageErrorsAndOutOfRangeFails) {
  EXPECT_EQ(gazedrop("export " + drive() + " --frames 10-5 --out " + out()).exit_code, 2);
  EXPECT_EQ(gazedrop("export " + drive() + " --frames x --out " + out()).exit_code, 2);
  EXPECT_EQ(gazedrop("export " + drive()).exit_code, 2);  // --out is required
  auto past = gazedrop("export " + drive() + " --frames 0-999 --out " + out() + " --no-model");
  EXPECT_EQ(past.exit_code, 1);
  EXPECT_NE(past.err.find("expected frames within 0-39"), std::string::npos) << past.err;
  auto both = gazedrop("export " + drive() + " --frames 1-2 --segments overtake --out " + out());
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_FALSE(fs::exists(tmp / "out" / "d_f000001_overlay.png"));
}

}  // namespace
