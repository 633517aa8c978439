// `gazedrop sim` as a user runs it: byte-identical output, refusal of a non-empty folder,
// dataset.json, and drives that `gazedrop info` accepts.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/drive/dataset.hpp"
#include "core/drive/drive.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;

std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = test::read_text(e.path());
  return files;
}

const std::string small = "--tracks T1,T5 --seconds 3 --seed 9 --fps 10 --recovery 0.1";

}  // namespace

TEST(CliSim, SameArgumentsGiveByteIdenticalFolders) {
  test::TempDir tmp;
  auto a = gazedrop("sim --out " + test::shell_quote((tmp / "a").string()) + " " + small);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  auto b = gazedrop("sim --out " + test::shell_quote((tmp / "b").string()) + " " + small);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ta = tree(tmp / "a"), tb = tree(tmp / "b");
  EXPECT_EQ(ta.size(), 2u * (30 + 3) + 1);  // frames, drive.json, frames.csv, gaze.csv; dataset.json
  EXPECT_TRUE(ta == tb);
  EXPECT_EQ(a.out.substr(0, a.out.find("wrote")), b.out.substr(0, b.out.find("wrote")));
  // A different seed changes the drives.
  auto c = gazedrop("sim --out " + test::shell_quote((tmp / "c").string()) +
                    " --tracks T1,T5 --seconds 3 --seed 10 --fps 10 --recovery 0.1");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(tree(tmp / "c").at("T1_01/gaze.csv"), ta.at("T1_01/gaze.csv"));
}

TEST(CliSim, WritesDrivesAndDatasetJsonThatInfoAccepts) {
  test::TempDir tmp;
  const fs::path out = tmp / "data";
  auto r = gazedrop("sim --out " + test::shell_quote(out.string()) +
                    " --tracks T2,T4 --trials 2 --seconds 2 --seed 1 --fps 10 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["drives"].size(), 4u);
  EXPECT_EQ(j["drives"][1]["name"], "T2_02");
  EXPECT_EQ(j["frames"], 80);
  Problems p;
  Dataset ds = Dataset::open(out, p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_EQ(ds.meta().seen, (std::vector<std::string>{"T1", "T2"}));
  EXPECT_EQ(ds.meta().unseen, (std::vector<std::string>{"T3", "T4", "T5"}));
  ASSERT_EQ(ds.drive_dirs().size(), 4u);
  Drive d = Drive::open(out / "T4_01", p);
  EXPECT_EQ(d.meta().width, 320);
  EXPECT_EQ(d.meta().height, 160);
  EXPECT_EQ(d.frame_count(), 20);
  EXPECT_EQ(d.meta().source,
            "gazedrop sim --tracks T2,T4 --trials 2 --seconds 2 --seed 1 --fps 10 --traffic light --recovery 0 --width "
            "320 --height 160");
  ASSERT_TRUE(d.meta().gaze.has_value());
  EXPECT_EQ(d.meta().gaze->device, "simulated eye tracker");
  EXPECT_EQ(d.meta().gaze->rate_hz, 60);
  EXPECT_EQ(d.gaze().size(), 120u);
  EXPECT_TRUE(d.has_recovery_column());
  EXPECT_EQ(d.image(19)->type(), CV_8UC1);
  auto info = gazedrop("info --deep " + test::shell_quote(out.string()));
  EXPECT_EQ(info.exit_code, 0) << info.out << info.err;
  EXPECT_NE(info.out.find("T4_02"), std::string::npos);
}

TEST(CliSim, RefusesANonEmptyFolderWithoutForce) {
  test::TempDir tmp;
  const fs::path out = tmp / "data";
  fs::create_directories(out);
  test::write_text(out / "notes.txt", "mine");
  test::write_text(out / "dataset.json",
                   R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm"})");
  const std::string args =
      "sim --out " + test::shell_quote(out.string()) + " --tracks T3 --seconds 1 --seed 1 --fps 10";
  auto r = gazedrop(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "T3_01"));
  // With --force: the drive is written, other files stay, the model entry is kept.
  r = gazedrop(args + " --force");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_text(out / "notes.txt"), "mine");
  auto j = nlohmann::json::parse(test::read_text(out / "dataset.json"));
  EXPECT_EQ(j["model"], "models/m.gdm");
  EXPECT_EQ(j["unseen"].size(), 3u);
  EXPECT_TRUE(fs::exists(out / "T3_01" / "frames" / "000009.png"));
}

TEST(CliSim, ForceNeverReplacesADriveWithLabelsOrABrokenDatasetJson) {
  test::TempDir tmp;
  const fs::path out = tmp / "data";
  const std::string args =
      "sim --out " + test::shell_quote(out.string()) + " --tracks T1,T2 --seconds 1 --fps 10 --force";
  ASSERT_EQ(gazedrop(args + " --seed 1").exit_code, 0);
  const std::string labels = R"({"format":"gazedrop-labels/1","generation":1,"segments":[]})";
  test::write_text(out / "T2_01" / "labels.json", labels);
  const std::string before = test::read_text(out / "T1_01" / "frames.csv");
  auto r = gazedrop(args + " --seed 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("T2_01"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("labels.json"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_text(out / "T2_01" / "labels.json"), labels);
  EXPECT_EQ(test::read_text(out / "T1_01" / "frames.csv"), before);  // nothing was written
  fs::remove(out / "T2_01" / "labels.json");
  test::write_text(out / "dataset.json", "{\"format\": \"gazedrop-dataset/1\", \"model\": ");
  r = gazedrop(args + " --seed 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("dataset.json"), std::string::npos) << r.err;
}

TEST(CliSim, BadArgumentsAreRefusedWithTheField) {
  test::TempDir tmp;
  const std::string out = " --out " + test::shell_quote((tmp / "x").string());
  auto r = gazedrop("sim" + out + " --seconds 1 --seed 1 --fps 7");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--fps"), std::string::npos) << r.err;
  r = gazedrop("sim" + out + " --seconds 1 --seed 1 --tracks T1,T9");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("T9"), std::string::npos) << r.err;
  r = gazedrop("sim" + out + " --seconds 1 --seed 1 --traffic jam");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--traffic"), std::string::npos) << r.err;
  r = gazedrop("sim" + out + " --seconds 1");  // --seed missing
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(tmp / "x"));
}

// A full disk (a 1 MB tmpfs): exit 1 with a message naming the file and the reason, no raw libpng
// message, and no partial drive or dataset folder left behind.
TEST(CliSim, FullDiskNamesTheFileAndLeavesNoPartialDrive) {
  test::TempDir tmp;
  const fs::path small_disk = tmp / "disk";
  fs::create_directories(small_disk);
  if (test::run("mount -t tmpfs -o size=1m tmpfs " + test::shell_quote(small_disk.string())).exit_code != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  struct Unmount {
    fs::path p;
    ~Unmount() { test::run("umount " + test::shell_quote(p.string())); }
  } unmount{small_disk};
  auto r = gazedrop("sim --out " + test::shell_quote((small_disk / "ds").string()) +
                    " --tracks T1,T2 --seconds 20 --seed 1 --fps 10");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("libpng"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((small_disk / "ds" / "T1_01").string() + "/"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(".tmp."), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(small_disk / "ds")) << "a partial dataset folder was left";
  // Into an existing dataset: the drives written before stay whole, the failed one is not kept.
  fs::create_directories(small_disk / "ds2");
  test::write_text(small_disk / "ds2" / "keep.txt", "x");
  auto f = gazedrop("sim --out " + test::shell_quote((small_disk / "ds2").string()) +
                    " --force --tracks T1,T2 --seconds 20 --seed 1 --fps 10");
  EXPECT_EQ(f.exit_code, 1) << f.err;
  for (const auto& e : fs::directory_iterator(small_disk / "ds2")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
    if (e.is_directory()) {
      EXPECT_TRUE(fs::exists(e.path() / "drive.json")) << "partial drive " << name;
    }
  }
}
