// The five built-in tracks. T1 and T2 are the seen (training) tracks; T3, T4 and T5 are held out and
// differ from them in geometry, scenery and lighting, as the paper's unseen tracks do.
#include <map>

#include "core/sim/track_style.hpp"
#include "core/util/problem.hpp"

namespace gd::sim {

namespace {

TrackStyle t1() {
  TrackStyle t;
  t.name = "T1";
  t.title = "countryside, sunny: gentle curves, trees and fields, hills";
  t.seen = true;
  t.seed = 0x7101;
  t.cruise_speed = 29;
  t.geometry = {80, 120, 400, 350, 1300, 150, 450, 80, 140, 0.3};
  Lighting& l = t.light;
  l.sky_top = 140;
  l.sky_horizon = 206;
  l.ground = 118;
  l.ground_near = 104;
  l.road = 92;
  l.shoulder = 106;
  l.marking = 218;
  l.road_block_amplitude = 4;
  l.tire_track = 0;
  l.fog_distance = 560;
  l.sun_azimuth = 2.4;
  l.sun_elevation = 0.7;
  l.ambient = 0.62;
  l.diffuse = 0.5;
  l.clouds = 16;
  l.cloud_tone = 226;
  t.skyline = {{SkylineKind::hills, 2.2, 150, 0.45}, {SkylineKind::treeline, 0.9, 80, 0.3}};
  t.objects = {
      {ObjectKind::tree, 9, 6, 45, 1.8, 3.2, 58, 86, 300, 0.8, 3},
      {ObjectKind::bush, 6, 3, 25, 0.7, 1.4, 70, 95, 0, 1, 3},
      {ObjectKind::field, 2.2, 8, 90, 25, 70, 100, 132, 0, 1, 3},
      {ObjectKind::pole, 2.2, 14, 14, 7, 8, 70, 80, 700, 0.5, 2},
      {ObjectKind::sign, 0.35, 2.6, 3.2, 2.4, 3.2, 190, 215, 0, 1, 2},
  };
  t.guard_rail_fraction = 0.15;
  return t;
}

TrackStyle t2() {
  TrackStyle t;
  t.name = "T2";
  t.title = "suburban, overcast: street lights, noise walls, houses";
  t.seen = true;
  t.seed = 0x7202;
  t.cruise_speed = 24;
  t.geometry = {60, 60, 250, 180, 700, 100, 300, 60, 100, 0.45};
  Lighting& l = t.light;
  l.sky_top = 176;
  l.sky_horizon = 190;
  l.ground = 120;
  l.ground_near = 112;
  l.road = 118;
  l.shoulder = 126;
  l.marking = 206;
  l.road_block_amplitude = 2;
  l.tire_track = 0;
  l.concrete_joints = true;
  l.fog_distance = 460;
  l.sun_azimuth = 1.0;
  l.sun_elevation = 1.2;
  l.ambient = 0.85;
  l.diffuse = 0.15;
  t.skyline = {{SkylineKind::hills, 1.4, 165, 0.5}, {SkylineKind::city, 1.6, 132, 0.35}};
  t.objects = {
      {ObjectKind::street_light, 2.0, 3.0, 3.0, 9, 9, 70, 80, 0, 1, 3},
      {ObjectKind::building, 2.6, 16, 45, 6, 11, 95, 150, 400, 0.7, 3},
      {ObjectKind::tree, 3, 6, 30, 1.6, 2.6, 72, 96, 0, 1, 3},
      {ObjectKind::sign, 0.7, 2.6, 3.2, 2.6, 3.6, 70, 90, 0, 1, 3},
      {ObjectKind::field, 1.2, 8, 40, 15, 40, 108, 132, 0, 1, 3},
  };
  t.wall_fraction = 0.35;
  t.median_barrier = true;
  return t;
}

TrackStyle t3() {
  TrackStyle t;
  t.name = "T3";
  t.title = "city at dusk: tall buildings, lamps, frequent curves";
  t.seen = false;
  t.seed = 0x7303;
  t.cruise_speed = 25;
  t.geometry = {50, 60, 220, 300, 600, 100, 300, 60, 100, 0.45};
  Lighting& l = t.light;
  l.sky_top = 38;
  l.sky_horizon = 104;
  l.ground = 58;
  l.ground_near = 50;
  l.road = 46;
  l.shoulder = 54;
  l.marking = 150;
  l.road_block_amplitude = 3;
  l.tire_track = 0;
  l.fog_distance = 420;
  l.sun_azimuth = 0.3;
  l.sun_elevation = 0.05;
  l.ambient = 0.75;
  l.diffuse = 0.2;
  l.dusk = true;
  l.exposure = 0.5;
  t.skyline = {{SkylineKind::city, 5.5, 30, 0.3}, {SkylineKind::city, 3.0, 22, 0.1}};
  t.objects = {
      {ObjectKind::building, 4.0, 16, 50, 12, 45, 34, 64, 0, 1, 3},
      {ObjectKind::street_light, 2.2, 3.0, 3.0, 10, 10, 30, 40, 0, 1, 3},
      {ObjectKind::sign, 0.6, 2.6, 3.2, 3.0, 4.0, 120, 150, 0, 1, 3},
  };
  t.median_barrier = true;
  t.wall_fraction = 0.15;
  return t;
}

TrackStyle t4() {
  TrackStyle t;
  t.name = "T4";
  t.title = "desert, bright: long straights, rocks and poles, mesas";
  t.seen = false;
  t.seed = 0x7404;
  t.cruise_speed = 31;
  t.geometry = {60, 500, 1200, 900, 2200, 250, 600, 120, 200, 0.2};
  Lighting& l = t.light;
  l.sky_top = 168;
  l.sky_horizon = 230;
  l.ground = 182;
  l.ground_near = 170;
  l.road = 104;
  l.shoulder = 150;
  l.marking = 236;
  l.road_block_amplitude = 5;
  l.tire_track = -4;
  l.fog_distance = 680;
  l.sun_azimuth = 3.6;
  l.sun_elevation = 0.9;
  l.ambient = 0.55;
  l.diffuse = 0.6;
  l.clouds = 5;
  l.cloud_tone = 236;
  t.skyline = {{SkylineKind::mesas, 2.6, 150, 0.45}};
  t.objects = {
      {ObjectKind::rock, 2.5, 4, 60, 0.6, 2.2, 120, 150, 0, 1, 3},
      {ObjectKind::bush, 2.5, 3, 40, 0.4, 0.8, 120, 140, 0, 1, 3},
      {ObjectKind::pole, 2.0, 18, 18, 7, 8, 90, 100, 0, 1, 1},
      {ObjectKind::sign, 0.3, 2.6, 3.2, 2.4, 3.0, 200, 225, 0, 1, 2},
      {ObjectKind::field, 1.0, 10, 120, 30, 80, 164, 196, 0, 1, 3},
  };
  return t;
}

TrackStyle t5() {
  TrackStyle t;
  t.name = "T5";
  t.title = "mountain forest, fog: tight bends, conifers, guard rails";
  t.seen = false;
  t.seed = 0x7505;
  t.cruise_speed = 22;
  t.geometry = {40, 30, 150, 170, 350, 80, 250, 50, 90, 0.55};
  Lighting& l = t.light;
  l.sky_top = 150;
  l.sky_horizon = 170;
  l.ground = 74;
  l.ground_near = 66;
  l.road = 82;
  l.shoulder = 90;
  l.marking = 196;
  l.road_block_amplitude = 3;
  l.tire_track = 0;
  l.fog_distance = 240;
  l.sun_azimuth = 1.5;
  l.sun_elevation = 1.0;
  l.ambient = 0.8;
  l.diffuse = 0.2;
  t.skyline = {{SkylineKind::mountains, 7.0, 120, 0.55}, {SkylineKind::treeline, 1.2, 60, 0.4}};
  t.objects = {
      {ObjectKind::conifer, 16, 3, 40, 1.6, 2.6, 36, 60, 0, 1, 3},
      {ObjectKind::rock, 0.8, 2, 14, 0.6, 1.6, 90, 110, 0, 1, 3},
      {ObjectKind::sign, 0.5, 2.6, 3.2, 2.4, 3.0, 190, 215, 0, 1, 2},
  };
  t.guard_rail_fraction = 0.9;
  return t;
}

const std::map<std::string, TrackStyle>& styles() {
  static const std::map<std::string, TrackStyle> m = {
      {"T1", t1()}, {"T2", t2()}, {"T3", t3()}, {"T4", t4()}, {"T5", t5()}};
  return m;
}

}  // namespace

const std::vector<std::string>& track_names() {
  static const std::vector<std::string> names = {"T1", "T2", "T3", "T4", "T5"};
  return names;
}

const TrackStyle& track_style(const std::string& name) {
  auto it = styles().find(name);
  if (it == styles().end())
    throw InputError("", 0, "track", "expected one of T1, T2, T3, T4, T5, found '" + name + "'");
  return it->second;
}

}  // namespace gd::sim
