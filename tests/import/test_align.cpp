// `gazedrop align` on a simulated drive, whose gaze looks into the bends before the steering turns
// (docs/simulator.md, "The gaze model"): its gaze written as a Pupil export on a clock of its own,
// started D seconds after the drive, is found D seconds late (relative to the same file unshifted,
// which measures the simulated driver's own lead against the assumed 1 s).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "core/drive/drive.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::contains;
using test::gazedrop;
using test::q;

// The drive's gaze from drive time `from` on, as Pupil's gaze_positions.csv on a clock starting at 7000 s.
void write_pupil(const Drive& d, double from, const fs::path& out) {
  std::string csv = "gaze_timestamp,world_index,confidence,norm_pos_x,norm_pos_y\n";
  char line[160];
  for (const GazeSample& g : d.gaze()) {
    if (g.t < from) continue;
    if (g.valid)
      std::snprintf(line, sizeof line, "%.6f,0,0.99,%.6f,%.6f\n", 7000 + g.t, g.x, 1 - g.y);
    else
      std::snprintf(line, sizeof line, "%.6f,0,0.0,,\n", 7000 + g.t);
    csv += line;
  }
  test::write_text(out, csv);
}

double offset_of(const test::TempDir& tmp, const fs::path& file) {
  auto r =
      gazedrop("align " + q(tmp / "sim" / "T1_01") + " --gaze " + q(file) + " --format pupil --max-offset 20 --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["confidence"], "high") << r.out;
  EXPECT_GT(j["correlation"].get<double>(), 0.3) << r.out;
  return j["offset_s"].get<double>();
}

TEST(Align, FindsTheOffsetOfAGazeClockFromTheSteering) {
  test::TempDir tmp;
  auto sim = gazedrop("sim --out " + q(tmp / "sim") + " --tracks T1 --trials 1 --seconds 150 --seed 5 --fps 5");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  Problems p;
  const Drive d = Drive::open(tmp / "sim" / "T1_01", p);
  write_pupil(d, 0, tmp / "whole.csv");
  write_pupil(d, 7.3, tmp / "late.csv");
  const double lead_error = offset_of(tmp, tmp / "whole.csv");  // the true offset is 0 here
  EXPECT_LT(std::abs(lead_error), 1.5) << "the simulated driver looks about 1 s ahead";
  // Within one frame period (0.2 s at 5 fps): the offsets tried step by frames.
  EXPECT_NEAR(offset_of(tmp, tmp / "late.csv") - lead_error, 7.3, 0.2 + 1e-9);
  auto text = gazedrop("align " + q(tmp / "sim" / "T1_01") + " --gaze " + q(tmp / "late.csv") + " --format pupil");
  EXPECT_TRUE(contains(text.out, "import     gazedrop import gaze --format pupil")) << text.out;
  EXPECT_TRUE(contains(text.out, "--offset ")) << text.out;
}

TEST(Align, EightSecondsAreTooFewToBeSure) {
  // DATAD's sample shares one clock (the truth is 0) but has 8 s: whatever the peak, not "high".
  const fs::path root = std::getenv("GAZEDROP_REALDATA") ? std::getenv("GAZEDROP_REALDATA") : GAZEDROP_REALDATA;
  const fs::path real = root / "datad" / "feature_0.csv";
  if (!fs::exists(real)) GTEST_SKIP() << real << " is absent (the shared real recordings are not on this machine)";
  test::TempDir tmp;
  ASSERT_EQ(gazedrop("import datad " + q(real) + " --out " + q(tmp / "d") + " --frame-size 5760x1010").exit_code, 0);
  auto r = gazedrop("align " + q(tmp / "d") + " --gaze " + q(real) +
                    " --format datad --frame-size 5760x1010 "
                    "--max-offset 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["confidence"], "low") << r.out;
  EXPECT_LT(j["overlap_s"].get<double>(), 30) << r.out;
}

TEST(Align, AStraightDriveIsRefusedWithTheReason) {
  test::TempDir tmp;
  // A simulated drive with its steering set to 0: nothing to align by.
  auto sim = gazedrop("sim --out " + q(tmp / "sim") + " --tracks T1 --trials 1 --seconds 10 --seed 5 --fps 5");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::string frames = "frame,t,steering,speed,overtake_button,recovery\n";
  for (int i = 0; i < 50; ++i) frames += std::to_string(i) + "," + std::to_string(i * 0.2) + ",0,20,0,0\n";
  test::write_text(tmp / "sim" / "T1_01" / "frames.csv", frames);
  Problems p;
  const Drive d = Drive::open(tmp / "sim" / "T1_01", p);
  write_pupil(d, 0, tmp / "g.csv");
  auto r = gazedrop("align " + q(tmp / "sim" / "T1_01") + " --gaze " + q(tmp / "g.csv") + " --format pupil --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "expected steering that varies")) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["ok"], false);
}

}  // namespace
