// The expert driver over long drives: lane keeping, overtakes and their button, recovery episodes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/sim_drive.hpp"
#include "core/sim/track.hpp"
#include "core/sim/track_style.hpp"

using namespace gd::sim;

namespace {
DriveSpec spec(const std::string& track, double seconds, TrafficDensity traffic, double recovery = 0) {
  DriveSpec s;
  s.track = track;
  s.seed = 11;
  s.seconds = seconds;
  s.fps = 20;
  s.traffic = traffic;
  s.recovery = recovery;
  return s;
}
}  // namespace

TEST(Expert, KeepsItsLaneOnEveryTrackWithoutTraffic) {
  for (const auto& name : track_names()) {
    const DriveLog log = simulate_drive(spec(name, 240, TrafficDensity::none), nullptr);
    double worst = 0, worst_heading = 0, max_steer = 0;
    for (const auto& f : log.frames) {
      ASSERT_EQ(f.status.lane, 1) << name << " t=" << f.row.t;
      ASSERT_TRUE(f.status.on_road) << name << " t=" << f.row.t;
      worst = std::max(worst, std::fabs(f.status.lane_offset));
      worst_heading = std::max(worst_heading, std::fabs(f.status.heading_error_deg));
      max_steer = std::max(max_steer, std::fabs(f.row.steering));
      ASSERT_FALSE(f.row.overtake_button);
    }
    // The car's wheels stay inside the lane lines (half lane 1.85 m, half car 0.93 m).
    EXPECT_LT(worst, 0.6) << name;
    EXPECT_LT(worst_heading, 2.0) << name;
    EXPECT_LT(max_steer, 2.0) << name;
    EXPECT_GT(log.frames.back().status.distance, 0.9 * 240 * track_style(name).cruise_speed) << name;
    EXPECT_EQ(log.off_road, 0) << name;
  }
}

TEST(Expert, SteersRightInRightCurvesAsTheRoadWheelAngle) {
  // Positive steering = right: in curves the label has the sign of the curvature and the size of
  // the road-wheel angle atan(L k) of the curve (2.7 m wheelbase).
  const DriveLog log = simulate_drive(spec("T5", 200, TrafficDensity::none), nullptr);
  const auto track = Track::make("T5", road_length_for(spec("T5", 200, TrafficDensity::none)));
  double right = 0, left = 0, err = 0;
  int nr = 0, nl = 0;
  for (const auto& f : log.frames) {
    const double k = track->road().curvature(f.status.s);
    if (std::fabs(k) < 1.0 / 350 || std::fabs(track->road().curvature(f.status.s + 30) - k) > 1e-4) continue;
    const double geometric = std::atan(2.7 * k) * 180 / M_PI;  // on an arc, away from its ends
    err = std::max(err, std::fabs(f.row.steering - geometric));
    if (k > 0) {
      right += f.row.steering;
      ++nr;
    } else {
      left += f.row.steering;
      ++nl;
    }
  }
  ASSERT_GT(nr, 50);
  ASSERT_GT(nl, 50);
  EXPECT_GT(right / nr, 0.4);
  EXPECT_LT(left / nl, -0.4);
  EXPECT_LT(err, 0.15);
}

TEST(Expert, OvertakesAreFlaggedFromTheChangeOutUntilTheReturnBegins) {
  int segments = 0;
  for (const char* name : {"T1", "T3"}) {
    const DriveLog log = simulate_drive(spec(name, 150, TrafficDensity::light), nullptr);
    EXPECT_EQ(log.collisions, 0) << name;
    EXPECT_EQ(log.off_road, 0) << name;
    const auto& fr = log.frames;
    for (std::size_t i = 0; i < fr.size(); ++i) {
      if (!fr[i].row.overtake_button) {
        // Outside the flagged part the car is in its home lane, or on its way back to it.
        if (fr[i].intent.manoeuvre != Manoeuvre::change_back)
          EXPECT_EQ(fr[i].status.lane, 1) << name << " t=" << fr[i].row.t;
        continue;
      }
      std::size_t j = i;
      while (j < fr.size() && fr[j].row.overtake_button) ++j;
      if (j == fr.size()) break;  // cut off by the end of the drive
      ++segments;
      // Pressed while still centred in the home lane...
      EXPECT_EQ(fr[i].status.lane, 1);
      EXPECT_LT(std::fabs(fr[i].status.lane_offset), 0.5);
      EXPECT_EQ(fr[i].intent.manoeuvre, Manoeuvre::change_out);
      EXPECT_GE(fr[i].intent.overtaken_id, 0);
      // ...held in the passing lane, past the car it was behind...
      EXPECT_EQ(fr[j - 1].status.lane, 0);
      EXPECT_EQ(fr[j - 1].intent.manoeuvre, Manoeuvre::pass);
      EXPECT_GT(static_cast<double>(j - i) / 20.0, 4.0);  // a manoeuvre of several seconds
      EXPECT_LT(static_cast<double>(j - i) / 20.0, 60.0);
      // ...and released as the return begins, which ends centred in the home lane within 6 s.
      EXPECT_EQ(fr[j].intent.manoeuvre, Manoeuvre::change_back);
      std::size_t k = j;
      while (k < fr.size() && fr[k].intent.manoeuvre == Manoeuvre::change_back) ++k;
      if (k == fr.size()) break;
      EXPECT_LE(static_cast<double>(k - j) / 20.0, 6.0);
      EXPECT_EQ(fr[k].status.lane, 1);
      EXPECT_LT(std::fabs(fr[k].status.lane_offset), 0.5);
      i = j;
    }
  }
  EXPECT_GE(segments, 4);
}

TEST(Expert, RecoveryFractionIsHonouredAndFlagged) {
  for (double fraction : {0.1, 0.25}) {
    const DriveLog log = simulate_drive(spec("T2", 200, TrafficDensity::none, fraction), nullptr);
    long flagged = 0;
    double off_flagged = 0, off_other = 0;
    long toward_centre = 0, drift_frames = 0;
    for (const auto& f : log.frames) {
      if (f.row.recovery) {
        ++flagged;
        off_flagged += std::fabs(f.status.lane_offset);
        if (f.intent.recovery == RecoveryPhase::drift && std::fabs(f.status.lane_offset) > 0.4) {
          ++drift_frames;
          // The recorded label steers back towards the lane centre, whatever the car did.
          if (f.row.steering * f.status.lane_offset < 0) ++toward_centre;
        }
      } else {
        off_other += std::fabs(f.status.lane_offset);
      }
    }
    const double share = static_cast<double>(flagged) / static_cast<double>(log.frames.size());
    EXPECT_NEAR(share, fraction, 0.35 * fraction) << fraction;
    EXPECT_EQ(flagged, log.recovery_frames);
    const double mean_flagged = off_flagged / static_cast<double>(flagged);
    const double mean_other = off_other / static_cast<double>(log.frames.size() - static_cast<std::size_t>(flagged));
    EXPECT_GT(mean_flagged, 3 * mean_other) << fraction;
    EXPECT_GT(mean_flagged, 0.3);
    ASSERT_GT(drift_frames, 20);
    EXPECT_GT(static_cast<double>(toward_centre) / static_cast<double>(drift_frames), 0.9);
    EXPECT_EQ(log.off_road, 0);
  }
  // Without --recovery nothing is flagged.
  const DriveLog none = simulate_drive(spec("T2", 60, TrafficDensity::none), nullptr);
  for (const auto& f : none.frames) ASSERT_FALSE(f.row.recovery);
}
