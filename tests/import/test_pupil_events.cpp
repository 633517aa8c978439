// Pupil Player's fixations.csv (each fixation over its whole duration) and blinks.csv (the samples
// during a blink invalid, when it lies beside gaze_positions.csv; refused as a gaze file itself).
#include <gtest/gtest.h>

#include "core/import/gaze_import.hpp"
#include "tests/import/import_test_support.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

TEST(PupilEvents, AFixationCoversItsWholeDuration) {
  test::TempDir tmp;
  const std::string file = test::write_variant(
      tmp, "fixations.csv",
      "id,start_timestamp,duration,start_frame_index,end_frame_index,norm_pos_x,norm_pos_y,dispersion,confidence,"
      "method,base_data\n"
      "1,100.0,100.0,10,13,0.5,0.25,1.2,0.9,3d,x\n"
      "2,100.2,30.0,16,17,0.25,0.5,1.0,0.3,3d,x\n"
      "3,100.5,0.0,25,25,0.75,0.75,1.0,0.95,3d,x\n");
  ImportReport r;
  const RawGaze g = read_gaze_file(GazeFormat::pupil, file, {}, r);
  // 100 ms in 20 ms steps: 6 samples from 100.0 to 100.1 at (0.5, 1 - 0.25).
  ASSERT_GE(g.samples.size(), 8u);
  for (int k = 0; k <= 5; ++k) {
    EXPECT_NEAR(g.samples[static_cast<std::size_t>(k)].t, 100.0 + 0.02 * k, 1e-9);
    EXPECT_TRUE(g.samples[static_cast<std::size_t>(k)].valid);
    EXPECT_FLOAT_EQ(g.samples[static_cast<std::size_t>(k)].y, 0.75f);
  }
  // The second is below the confidence threshold: one invalid sample at its start; the third, of
  // no duration, one sample.
  EXPECT_NEAR(g.samples[6].t, 100.2, 1e-9);
  EXPECT_FALSE(g.samples[6].valid);
  EXPECT_EQ(g.samples.size(), 8u);
  EXPECT_EQ(g.samples[7].index, 25);
  EXPECT_EQ(r.invalid.count("confidence below 0.6"), 1);
}

TEST(PupilEvents, BlinksBesideTheGazeMakeItsSamplesInvalidAndAloneAreRefused) {
  test::TempDir tmp;
  const std::string gaze = test::write_variant(tmp, "gaze_positions.csv", test::fixture_text("pupil_new.csv"));
  ImportReport before;
  const RawGaze all = read_gaze_file(GazeFormat::pupil, gaze, {}, before);
  ASSERT_TRUE(all.samples[9].valid);  // 100.036
  ASSERT_TRUE(all.samples[0].valid);
  const std::string blinks = test::write_variant(
      tmp, "blinks.csv",
      "id,start_timestamp,duration,end_timestamp,start_frame_index,index,end_frame_index,confidence,filter_response,"
      "base_data\n"
      "1,100.034,4.0,100.038,13,13,13,0.8,x,x\n");
  ImportReport r;
  const RawGaze g = read_gaze_file(GazeFormat::pupil, gaze, {}, r);
  EXPECT_FALSE(g.samples[9].valid);
  EXPECT_TRUE(g.samples[0].valid);
  EXPECT_EQ(r.invalid.count("in a blink (blinks.csv)"), 1);
  const std::string why = test::refusal([&] {
    ImportReport x;
    read_gaze_file(GazeFormat::pupil, blinks, {}, x);
  });
  EXPECT_NE(why.find("found a Pupil blinks.csv"), std::string::npos) << why;
}

}  // namespace
