// Closed-loop evaluation: the references (the expert makes no infraction, always-straight leaves its
// lane where the road's geometry says), the Table 2 arithmetic, and reproducibility.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/closed_loop.hpp"
#include "core/sim/track.hpp"
#include "core/sim/track_style.hpp"
#include "core/sim/vehicle.hpp"

using namespace gd::sim;

namespace {

ClosedLoopConfig closed_loop_config(const std::string& track, double km, TrafficDensity traffic, int episodes = 1) {
  ClosedLoopConfig c;
  c.track = track;
  c.km = km;
  c.traffic = traffic;
  c.episodes = episodes;
  c.seed = 5;
  return c;
}

// Where a car that holds the wheel straight from the centre of lane 1 at road position `start`
// (its body centre) first has its body centre `threshold` m off that lane's centre: the distance
// along the road, found by walking the straight line and projecting onto the road.
double predicted_lane_exit(const Road& road, const VehicleSpec& spec, double start, double threshold) {
  const double rear_s = start - spec.centre_offset();
  double x, y;
  road.point(rear_s, Lanes::centre(1), x, y);
  const double h = road.pose(rear_s).heading;
  x += spec.centre_offset() * std::cos(h);
  y += spec.centre_offset() * std::sin(h);
  double s_hint = start;
  for (double d = 0; d < 20000; d += 0.05) {
    const Road::Frenet f = road.project(x + d * std::cos(h), y + d * std::sin(h), s_hint);
    s_hint = f.s;
    if (std::fabs(f.lateral - Lanes::centre(1)) > threshold) return f.s - start;
  }
  return -1;
}

}  // namespace

TEST(ClosedLoop, TheExpertMakesNoInfractionOnAnyTrack) {
  for (const auto& name : track_names()) {
    const auto episodes = run_closed_loop(closed_loop_config(name, 2, TrafficDensity::light, 2), expert_policy());
    ASSERT_EQ(episodes.size(), 2u);
    for (const EpisodeResult& e : episodes) {
      EXPECT_TRUE(e.infractions.empty()) << name << " episode " << e.episode << ": " << e.infractions.size()
                                         << " infractions, first " << to_string(e.infractions.front().kind);
      EXPECT_GE(e.distance, 2000) << name;
      // Every attempt succeeds but one still under way when the episode ends, which is not judged.
      EXPECT_LE(e.overtakes_unfinished, 1) << name;
      EXPECT_EQ(e.overtakes_succeeded, e.overtakes_started - e.overtakes_unfinished) << name;
    }
    const ClosedLoopSummary s = summarise(episodes);
    EXPECT_EQ(s.infractions, 0) << name;
    EXPECT_TRUE(s.between_is_lower_bound);
    EXPECT_NEAR(s.mean_distance_to_first, s.km * 1000 / 2, 1e-9);
  }
}

TEST(ClosedLoop, TheExpertCompletesEveryOvertakeInAnyTraffic) {
  for (TrafficDensity traffic : {TrafficDensity::light, TrafficDensity::dense}) {
    const auto episodes = run_closed_loop(closed_loop_config("T1", 3, traffic, 2), expert_policy());
    const ClosedLoopSummary s = summarise(episodes);
    EXPECT_GE(s.overtakes_started, 2);
    // An attempt still under way when the episode ends is neither a success nor a failure.
    EXPECT_LE(s.overtakes_unfinished, s.episodes);
    EXPECT_EQ(s.overtakes_succeeded, s.overtakes_started - s.overtakes_unfinished);
    EXPECT_DOUBLE_EQ(s.overtake_success, 1.0);
    EXPECT_EQ(s.infractions, 0);
  }
}

// The overtake command ends as the return begins; the car then has a few seconds to get back.
TEST(ClosedLoop, ReturningLateFromAnOvertakeIsALaneInfraction) {
  ClosedLoopConfig c = closed_loop_config("T1", 3, TrafficDensity::light, 1);
  const auto expert = run_closed_loop(c, expert_policy());
  ASSERT_GE(expert[0].overtakes_started - expert[0].overtakes_unfinished, 1);
  // Holds the passing lane for 10 s after the command ends, then steers as the expert would.
  double released = -1;
  bool was_on = false;
  auto lingering = [&](const PolicyFrame& f) {
    if (was_on && !f.overtake()) released = f.t();
    was_on = f.overtake();
    if (released >= 0 && f.t() - released < 10) {
      const double off = f.status().lateral - Lanes::centre(0);  // + right of the passing lane's centre
      return -2.0 * off - 20.0 * f.status().heading_error_deg / 57.3;
    }
    return f.expert_steering();
  };
  const EpisodeResult r = run_episode(c, 0, lingering);
  ASSERT_FALSE(r.infractions.empty());
  EXPECT_EQ(r.infractions.front().kind, InfractionKind::lane);
  EXPECT_TRUE(r.infractions.front().during_overtake);
  EXPECT_EQ(r.overtakes_succeeded, 0);
}

TEST(ClosedLoop, StraightAheadLeavesTheLaneWhereTheGeometryPredicts) {
  for (const std::string name : {"T5", "T3"}) {
    ClosedLoopConfig c = closed_loop_config(name, 1.5, TrafficDensity::none);
    c.seed = 9;
    const EpisodeResult r = run_episode(c, 0, zero_policy());
    ASSERT_GE(r.infractions.size(), 3u) << name << ": a straight car on a winding road leaves its lane";
    const auto track = Track::make(name, 30000);
    const VehicleSpec spec;
    // The first exit, from the episode's start...
    double start = r.start_s;
    const double first = predicted_lane_exit(track->road(), spec, start, c.lane_threshold);
    EXPECT_NEAR(r.infractions[0].distance, first, 3.0) << name;
    // ...and the next ones, each from where the intervention put the car back.
    for (std::size_t i = 1; i < 3; ++i) {
      start = r.start_s + r.infractions[i - 1].distance;
      const double next = predicted_lane_exit(track->road(), spec, start, c.lane_threshold);
      EXPECT_NEAR(r.infractions[i].distance - r.infractions[i - 1].distance, next, 3.0) << name << " exit " << i;
    }
    for (const InfractionEvent& e : r.infractions) EXPECT_EQ(e.kind, InfractionKind::lane) << name;
  }
}

TEST(ClosedLoop, TheSameConfigGivesTheSameEpisodes) {
  ClosedLoopConfig c = closed_loop_config("T2", 0.5, TrafficDensity::dense, 2);
  // A policy that weaves, so that infractions and overtakes both happen.
  auto weave = [](const PolicyFrame& f) { return f.expert_steering() + 1.5 * std::sin(0.7 * f.t()); };
  const auto a = run_closed_loop(c, weave), b = run_closed_loop(c, weave);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frames, b[i].frames);
    EXPECT_EQ(a[i].distance, b[i].distance);
    ASSERT_EQ(a[i].infractions.size(), b[i].infractions.size());
    for (std::size_t k = 0; k < a[i].infractions.size(); ++k)
      EXPECT_EQ(a[i].infractions[k].frame, b[i].infractions[k].frame);
  }
  EXPECT_NE(a[0].start_s, a[1].start_s);
  EXPECT_EQ(episode_start(c, 1), a[1].start_s);
}

TEST(ClosedLoop, SummaryFollowsTheDefinitions) {
  EpisodeResult a, b;
  a.distance = 2000;
  a.infractions = {{InfractionKind::lane, 10, 300, false}, {InfractionKind::collision, 50, 900, true}};
  a.overtakes_started = 2;
  a.overtakes_succeeded = 1;
  b.distance = 2000;
  b.infractions = {{InfractionKind::off_road, 70, 1200, false}};
  b.overtakes_started = 3;
  b.overtakes_succeeded = 2;
  b.overtakes_unfinished = 1;  // not judged
  const ClosedLoopSummary s = summarise({a, b});
  EXPECT_DOUBLE_EQ(s.km, 4);
  EXPECT_EQ(s.infractions, 3);
  EXPECT_EQ(s.lane, 1);
  EXPECT_EQ(s.off_road, 1);
  EXPECT_EQ(s.collision, 1);
  EXPECT_DOUBLE_EQ(s.mean_distance_to_first, (300 + 1200) / 2.0);
  EXPECT_DOUBLE_EQ(s.mean_distance_between, 4000 / 3.0);
  EXPECT_DOUBLE_EQ(s.infractions_per_km, 0.75);
  EXPECT_DOUBLE_EQ(s.overtake_success, 0.75);
  EXPECT_FALSE(s.between_is_lower_bound);
}

TEST(ClosedLoop, TheViewIsRenderedOnlyWhenAPolicyLooks) {
  ClosedLoopConfig c = closed_loop_config("T4", 0.2, TrafficDensity::light);
  long rendered = 0;
  run_episode(c, 0, zero_policy(),
              [&](const EpisodeResult&, const ClosedLoopFrame& f) { rendered += f.input.rendered(); });
  EXPECT_EQ(rendered, 0);
  const EpisodeResult r = run_episode(c, 0, [](const PolicyFrame& f) {
    EXPECT_EQ(f.view().cols, 320);
    EXPECT_EQ(f.view().rows, 160);
    EXPECT_EQ(f.view().type(), CV_8UC1);
    return f.expert_steering();
  });
  EXPECT_GT(r.frames, 0);
}

TEST(ClosedLoop, RefusesABadConfiguration) {
  ClosedLoopConfig c = closed_loop_config("T9", 2, TrafficDensity::none);
  EXPECT_THROW(run_closed_loop(c, zero_policy()), gd::InputError);
  c = closed_loop_config("T1", 0, TrafficDensity::none);
  EXPECT_THROW(run_closed_loop(c, zero_policy()), gd::InputError);
}
