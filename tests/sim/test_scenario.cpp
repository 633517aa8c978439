// The step API as a policy uses it: determinism, infractions, respawn, cruise control, limits.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/expert.hpp"
#include "core/sim/scenario.hpp"
#include "core/util/problem.hpp"

using namespace gd::sim;

namespace {
ScenarioConfig scenario_config(const char* track, TrafficDensity traffic = TrafficDensity::none) {
  ScenarioConfig c;
  c.track = track;
  c.seed = 5;
  c.traffic = traffic;
  c.fps = 20;
  c.road_length = 6000;
  return c;
}
}  // namespace

TEST(Scenario, SameConfigAndCommandsGiveTheSameStatesAndPixels) {
  Scenario a(scenario_config("T2", TrafficDensity::dense)), b(scenario_config("T2", TrafficDensity::dense));
  cv::Mat ia, ib;
  for (int i = 0; i < 60; ++i) {
    const double cmd = 0.4 * std::sin(i * 0.1);
    const EgoStatus& sa = a.step(cmd);
    const EgoStatus& sb = b.step(cmd);
    ASSERT_EQ(sa.s, sb.s);
    ASSERT_EQ(sa.lateral, sb.lateral);
    ASSERT_EQ(sa.speed, sb.speed);
  }
  a.render(ia);
  b.render(ib);
  ASSERT_EQ(ia.type(), CV_8UC1);
  EXPECT_EQ(ia.size(), cv::Size(320, 160));
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0);
  // reset() replays the same start.
  a.reset();
  Scenario c(scenario_config("T2", TrafficDensity::dense));
  a.step(0.2);
  c.step(0.2);
  EXPECT_EQ(a.status().s, c.status().s);
  EXPECT_EQ(a.traffic().cars().size(), c.traffic().cars().size());
}

TEST(Scenario, SteeringOffTheRoadIsAnInfractionAndRespawnRecovers) {
  Scenario sc(scenario_config("T1"));
  EXPECT_TRUE(sc.status().on_road);
  int events = 0;
  double when = -1;
  for (int i = 0; i < 200 && events == 0; ++i) {
    const EgoStatus& st = sc.step(3.0);  // hard right
    if (st.infraction == Infraction::off_road) {
      ++events;
      when = st.t;
    }
  }
  ASSERT_EQ(events, 1);
  EXPECT_FALSE(sc.status().on_road);
  EXPECT_EQ(sc.status().off_road_count, 1);
  EXPECT_GT(sc.status().lateral, 3.5);  // it left on the right
  EXPECT_GT(sc.status().heading_error_deg, 0.5);
  EXPECT_GT(when, 0.5);
  // Staying off the road is one infraction, not one per step.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(sc.step(3.0).infraction, Infraction::none);
  EXPECT_EQ(sc.status().off_road_count, 1);
  sc.respawn();
  EXPECT_TRUE(sc.status().on_road);
  EXPECT_NEAR(sc.status().lane_offset, 0, 1e-6);
  EXPECT_NEAR(sc.status().heading_error_deg, 0, 1e-6);
  EXPECT_EQ(sc.status().off_road_count, 1);
}

TEST(Scenario, SteeringIntoACarAlongsideIsACollision) {
  Scenario sc(scenario_config("T4"));
  // A car in the right lane, level with the ego, at the same speed.
  sc.traffic().add_car(2, sc.ego_s(), sc.ego().speed);
  int collisions = 0;
  for (int i = 0; i < 80; ++i) {
    if (sc.step(1.5).infraction == Infraction::collision) ++collisions;
    if (collisions) break;
  }
  EXPECT_EQ(collisions, 1);
  EXPECT_TRUE(sc.status().collision);
  EXPECT_EQ(sc.status().collision_count, 1);
  EXPECT_TRUE(sc.status().on_road);
}

TEST(Scenario, CruiseControlFollowsASlowCarWithoutHittingIt) {
  Scenario sc(scenario_config("T4"));
  const int id = sc.traffic().add_car(1, sc.ego_s() + 60, 18.0);
  for (int i = 0; i < 20 * 40; ++i) {
    const EgoStatus& st = sc.step(ExpertDriver::pure_pursuit(sc, sc.ego_s() + 28, 0));
    ASSERT_FALSE(st.collision) << st.t;
  }
  EXPECT_EQ(sc.status().lead_id, id);
  EXPECT_NEAR(sc.status().speed, 18.0, 0.5);
  EXPECT_GT(sc.status().lead_gap, 15);
  EXPECT_LT(sc.status().lead_gap, 45);
  EXPECT_NEAR(sc.status().distance, sc.status().s, 1e-9);
  EXPECT_GT(sc.status().odometer, sc.status().distance - 1);
}

TEST(Scenario, StatusReportsOffsetsAndTime) {
  ScenarioConfig c = scenario_config("T1");
  c.lane = 2;
  c.fps = 10;
  Scenario sc(c);
  EXPECT_EQ(sc.status().lane, 2);
  EXPECT_NEAR(sc.status().lateral, Lanes::width, 1e-9);
  sc.step(0);
  EXPECT_DOUBLE_EQ(sc.status().t, 0.1);
  EXPECT_EQ(sc.tick(), 60);
}

TEST(Scenario, RefusesBadConfigs) {
  ScenarioConfig c = scenario_config("T1");
  c.fps = 7;
  EXPECT_THROW(Scenario{c}, gd::InputError);
  c = scenario_config("T9");
  EXPECT_THROW(Scenario{c}, gd::InputError);
  c = scenario_config("T1");
  c.lane = 3;
  EXPECT_THROW(Scenario{c}, gd::InputError);
}

TEST(Scenario, TickObserverRunsAtItsRate) {
  Scenario sc(scenario_config("T3"));
  std::vector<double> times;
  sc.set_tick_observer(60, [&](const Scenario& s) { times.push_back(s.time()); });
  for (int i = 0; i < 20; ++i) sc.step(0);  // 1 s
  ASSERT_EQ(times.size(), 60u);
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_DOUBLE_EQ(times[k], static_cast<double>(k) / 60.0);
}
