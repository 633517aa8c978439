// Road, camera and vehicle geometry against closed-form values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/camera.hpp"
#include "core/sim/road.hpp"
#include "core/sim/track.hpp"
#include "core/sim/vehicle.hpp"

using namespace gd::sim;

TEST(Road, ArcOfConstantCurvatureClosesACircle) {
  // The road is sampled every metre, so the test circle has a whole number of metres.
  const double len = 1256, k = 2 * M_PI / len, r = 1 / k;
  Road road({{len, k, k}}, 0);
  const Pose2 a = road.pose(0), b = road.pose(len), q = road.pose(len / 4);
  EXPECT_NEAR(b.x, a.x, 1e-3);
  EXPECT_NEAR(b.y, a.y, 1e-3);
  EXPECT_NEAR(b.heading - a.heading, 2 * M_PI, 1e-9);
  // A quarter circle to the right (y grows): centre at (0, r).
  EXPECT_NEAR(q.x, r, 1e-3);
  EXPECT_NEAR(q.y, r, 1e-3);
  EXPECT_NEAR(road.curvature(100), k, 1e-12);
}

TEST(Road, ClothoidHeadingIsTheIntegralOfCurvature) {
  // Curvature 0 -> k over L: heading gain k L / 2.
  const double k = 1.0 / 300, len = 120;
  Road road({{len, 0, k}, {50, k, k}}, 0);
  EXPECT_NEAR(road.pose(len).heading, 0.5 * k * len, 1e-9);
  EXPECT_NEAR(road.curvature(60), 0.5 * k, 1e-12);
}

TEST(Road, ProjectInvertsPoint) {
  const auto track = Track::make("T5", 3000);
  const Road& road = track->road();
  for (double s = 10; s < 2500; s += 97.3) {
    for (double lateral : {-7.0, -1.85, 0.0, 3.7, 9.0}) {
      double x, y;
      road.point(s, lateral, x, y);
      const auto f = road.project(x, y, s + 6.0);
      EXPECT_NEAR(f.s, s, 1e-5) << s << " " << lateral;
      EXPECT_NEAR(f.lateral, lateral, 1e-5) << s << " " << lateral;
    }
  }
}

TEST(Tracks, DifferInGeometryAndAreStablePrefixes) {
  // A longer build starts with the same road.
  const auto a = Track::make("T2", 2000), b = Track::make("T2", 9000);
  for (double s = 0; s < 1900; s += 50) {
    EXPECT_EQ(a->road().pose(s).x, b->road().pose(s).x);
    EXPECT_EQ(a->road().pose(s).heading, b->road().pose(s).heading);
  }
  // T5 bends far more than T4: mean |curvature| over 5 km.
  auto mean_abs_k = [](const char* name) {
    const auto t = Track::make(name, 6000);
    double sum = 0;
    for (double s = 0; s < 5000; s += 5) sum += std::fabs(t->road().curvature(s));
    return sum / 1000;
  };
  EXPECT_GT(mean_abs_k("T5"), 4 * mean_abs_k("T4"));
  // Radii stay highway-like: nowhere tighter than 150 m.
  for (const char* name : {"T1", "T2", "T3", "T4", "T5"}) {
    const auto t = Track::make(name, 6000);
    for (double s = 0; s < 5000; s += 2) EXPECT_LE(std::fabs(t->road().curvature(s)), 1.0 / 150) << name << " " << s;
  }
}

TEST(Camera, HorizonAndGroundRows) {
  Camera cam(320, 160);
  EXPECT_NEAR(cam.horizon_row(), 0.37 * 160, 1e-9);
  EXPECT_NEAR(cam.pitch() * 180 / M_PI, 4.29, 0.01);
  EXPECT_NEAR(cam.focal(), 160 / std::tan(M_PI / 6), 1e-9);
  cam.set_pose(0, 0, 0);
  // A ground point 20 m ahead of the eye, straight on: centre column, below the horizon, and the
  // row maps back to 20 m.
  double u, v;
  ASSERT_TRUE(cam.project(cam.eye_x() + 20, 0, 0, u, v));
  EXPECT_NEAR(u, 160, 1e-9);
  EXPECT_GT(v, cam.horizon_row());
  EXPECT_NEAR(cam.ground_distance_at_row(v), 20, 1e-9);
  // A point to the right (+y) appears right of centre; a point up appears higher.
  double u2, v2;
  ASSERT_TRUE(cam.project(cam.eye_x() + 20, 2, 0, u2, v2));
  EXPECT_NEAR(u2 - 160, cam.focal() * 2 / (20 * std::cos(cam.pitch()) + 1.2 * std::sin(cam.pitch())), 1e-9);
  ASSERT_TRUE(cam.project(cam.eye_x() + 20, 0, 3, u2, v2));
  EXPECT_LT(v2, cam.horizon_row());
  EXPECT_FALSE(cam.project(cam.eye_x() - 5, 0, 0, u2, v2));
}

TEST(Vehicle, BicycleDrivesTheCircleOfItsSteeringAngle) {
  VehicleSpec spec;
  VehicleState st;
  st.speed = 20;
  st.steer = 2.0 * M_PI / 180;
  const double radius = spec.wheelbase / std::tan(st.steer);
  const double period = 2 * M_PI * radius / st.speed;
  const int n = static_cast<int>(std::round(period * 600));
  for (int i = 0; i < n; ++i) bicycle_step(st, spec, st.steer, 0, period / n);
  EXPECT_NEAR(st.x, 0, 1e-6 * radius);
  EXPECT_NEAR(st.y, 0, 1e-6 * radius);
  EXPECT_NEAR(st.heading, 2 * M_PI, 1e-9);
  // Positive steering turns right: after a quarter of the circle y = +radius.
  VehicleState q;
  q.speed = 20;
  q.steer = st.steer;
  for (int i = 0; i < n / 4; ++i) bicycle_step(q, spec, q.steer, 0, period / n);
  EXPECT_NEAR(q.y, radius, 0.01 * radius);
}

TEST(Vehicle, SteeringIsRateLimited) {
  VehicleSpec spec;
  VehicleState st;
  st.speed = 20;
  for (int i = 0; i < 60; ++i) bicycle_step(st, spec, 1.0, 0, 1.0 / 600);  // 0.1 s towards 57 deg
  EXPECT_NEAR(st.steer * 180 / M_PI, 3.0, 1e-9);                           // 30 deg/s
}

TEST(Vehicle, BoxOverlap) {
  OrientedBox a{0, 0, 0, 2.3, 0.9};
  EXPECT_TRUE(boxes_overlap(a, {4.5, 0, 0, 2.3, 0.9}));
  EXPECT_FALSE(boxes_overlap(a, {4.7, 0, 0, 2.3, 0.9}));
  EXPECT_FALSE(boxes_overlap(a, {0, 1.9, 0, 2.3, 0.9}));
  EXPECT_TRUE(boxes_overlap(a, {0, 1.9, 0.3, 2.3, 0.9}));  // rotated into it
}
