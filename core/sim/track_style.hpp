// What makes one track differ from another: the geometry of its curves, its scenery (skyline,
// roadside objects and their density), the ground and road surfaces, and the lighting. The five
// built-in styles are defined in tracks.cpp; everything random about a track is drawn from its own
// fixed seed, so a track is the same road with the same scenery on every run and for every --seed.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace gd::sim {

struct GeometryStyle {
  double first_straight = 80;  // m before the first curve (short drives see curves)
  double straight_min = 100, straight_max = 400;
  double radius_min = 500, radius_max = 1200;        // m
  double arc_min = 150, arc_max = 400;               // m of constant curvature
  double transition_min = 60, transition_max = 120;  // m of clothoid in and out
  double reverse_probability = 0.3;                  // a curve follows the last one directly, bending the other way
};

enum class ObjectKind { tree, conifer, bush, rock, pole, street_light, sign, building, field };

// Roadside objects of one kind: a Poisson count per 100 m of each roadside, optionally only in
// "zones" (stretches of zone_length m that each hold the kind with probability zone_probability).
struct ObjectSpec {
  ObjectKind kind = ObjectKind::tree;
  double per_100m = 5;
  double lateral_min = 10, lateral_max = 40;  // m beyond the outer edge line
  double size_min = 1, size_max = 2;          // kind-specific (tree crown radius, building height, ...)
  int tone_min = 60, tone_max = 90;           // gray level before lighting and haze
  double zone_length = 0, zone_probability = 1;
  int sides = 3;  // 1 = left, 2 = right, 3 = both
};

enum class SkylineKind { hills, mountains, city, mesas, treeline };

struct SkylineLayer {
  SkylineKind kind = SkylineKind::hills;
  double max_elevation_deg = 2;
  int tone = 120;
  double haze = 0.5;  // 0 = own tone, 1 = the horizon haze colour
};

struct Lighting {
  int sky_top = 150, sky_horizon = 205;  // the horizon colour is also the haze (fog) colour
  int ground = 110, ground_near = 100;   // ground colour far and near (a mild gradient)
  int road = 90, shoulder = 100, marking = 215;
  int road_block_amplitude = 4;  // asphalt patches: tone varies by +-this per 32 m block
  int tire_track = 0;            // darker wheel tracks in each lane (0 = none; they cost ~30% PNG size)
  bool concrete_joints = false;  // transverse joints every 6 m (concrete road)
  double fog_distance = 500;     // m at which everything has faded into the haze
  double sun_azimuth = 2.2, sun_elevation = 0.6;  // radians, world frame
  double ambient = 0.7, diffuse = 0.45;           // face shade = ambient + diffuse * max(0, n . sun)
  bool dusk = false;                              // lamps and tail lights glow, windows lit
  double exposure = 1.0;                          // gain on the tones of objects and cars (dusk < 1)
  int clouds = 0;                                 // flat cloud shapes in the sky
  int cloud_tone = 225;
};

struct TrackStyle {
  std::string name;          // "T1"
  std::string title;         // "countryside, sunny"
  bool seen = true;          // a training track (T1, T2) or a held-out one (T3..T5)
  std::uint64_t seed = 1;    // the track's own randomness (geometry, scenery, skyline)
  double cruise_speed = 28;  // m/s, chosen so that lateral acceleration stays below ~3 m/s^2
  GeometryStyle geometry;
  Lighting light;
  std::vector<SkylineLayer> skyline;  // far to near
  std::vector<ObjectSpec> objects;
  double guard_rail_fraction = 0;  // share of the road with guard rails (per side, in zones)
  double wall_fraction = 0;        // share with noise-barrier walls
  bool median_barrier = false;     // a low concrete barrier left of lane 0
};

// The built-in tracks T1..T5. Throws InputError naming the known tracks for an unknown name.
const TrackStyle& track_style(const std::string& name);
const std::vector<std::string>& track_names();

}  // namespace gd::sim
