#include "core/sim/scenery.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/rng.hpp"

namespace gd::sim {

namespace {

bool zone_active(const TrackStyle& style, const ObjectSpec& spec, std::size_t spec_index, double s, int side) {
  if (spec.zone_length <= 0 || spec.zone_probability >= 1) return true;
  const auto zone = static_cast<std::int64_t>(std::floor(s / spec.zone_length));
  Rng rng(hash_key(
      {style.seed, 0x20e, spec_index, static_cast<std::uint64_t>(zone), static_cast<std::uint64_t>(side + 2)}));
  return rng.uniform() < spec.zone_probability;
}

void fill_object(SceneryObject& o, const ObjectSpec& spec, Rng& rng) {
  o.size = rng.uniform(spec.size_min, spec.size_max);
  o.tone = rng.uniform_int(spec.tone_min, spec.tone_max);
  o.variant = static_cast<std::uint32_t>(rng.next() >> 32);
  switch (o.kind) {
    case ObjectKind::tree:
      o.width = o.depth = 2 * o.size;
      o.height = o.size * rng.uniform(2.2, 3.0) + 1.5;
      break;
    case ObjectKind::conifer:
      o.width = o.depth = 2 * o.size;
      o.height = o.size * rng.uniform(4.5, 6.5);
      break;
    case ObjectKind::bush:
    case ObjectKind::rock:
      o.width = o.depth = 2 * o.size;
      o.height = o.size * (o.kind == ObjectKind::rock ? rng.uniform(0.6, 1.1) : rng.uniform(0.9, 1.3));
      break;
    case ObjectKind::pole:
    case ObjectKind::street_light:
      o.width = o.depth = 0.25;
      o.height = o.size;
      break;
    case ObjectKind::sign:
      o.width = rng.uniform(2.2, 4.0);  // board width
      o.depth = 0.1;
      o.height = o.size;  // board top above ground
      break;
    case ObjectKind::building:
      o.height = o.size;
      o.width = rng.uniform(10, 34);  // along the road
      o.depth = rng.uniform(10, 22);  // across
      break;
    case ObjectKind::field:
      o.width = o.size;  // along the road
      o.depth = rng.uniform(0.4, 1.0) * o.size;
      o.height = 0;
      break;
  }
}

}  // namespace

void scenery_between(const Track& track, double s0, double s1, std::vector<SceneryObject>& out) {
  out.clear();
  const TrackStyle& style = track.style();
  const auto first = static_cast<std::int64_t>(std::floor(s0 / scenery_chunk));
  const auto last = static_cast<std::int64_t>(std::floor(s1 / scenery_chunk));
  for (std::int64_t chunk = first; chunk <= last; ++chunk) {
    const double chunk_s = static_cast<double>(chunk) * scenery_chunk;
    for (int side = -1; side <= 1; side += 2) {
      for (std::size_t si = 0; si < style.objects.size(); ++si) {
        const ObjectSpec& spec = style.objects[si];
        if (!(spec.sides & (side < 0 ? 1 : 2))) continue;
        if (!zone_active(style, spec, si, chunk_s, side)) continue;
        Rng rng(
            hash_key({style.seed, 0x0b1, static_cast<std::uint64_t>(chunk), static_cast<std::uint64_t>(side + 2), si}));
        // Regularly spaced kinds (street lights, poles) sit on a grid; the others are Poisson.
        const bool regular = spec.kind == ObjectKind::street_light || spec.kind == ObjectKind::pole;
        int count;
        double spacing = 0;
        if (regular) {
          spacing = 100.0 / spec.per_100m;
          count = static_cast<int>(scenery_chunk / spacing + 0.5);
        } else {
          count = rng.poisson(spec.per_100m * scenery_chunk / 100.0);
        }
        for (int k = 0; k < count; ++k) {
          SceneryObject o;
          o.kind = spec.kind;
          o.side = side;
          o.id = hash_key({static_cast<std::uint64_t>(chunk), static_cast<std::uint64_t>(side + 2), si,
                           static_cast<std::uint64_t>(k)});
          o.s = regular ? chunk_s + (k + 0.5) * spacing : chunk_s + rng.uniform(0, scenery_chunk);
          fill_object(o, spec, rng);
          double beyond = rng.uniform(spec.lateral_min, spec.lateral_max);
          // Keep the object's footprint off the shoulder, and behind walls and guard rails.
          const double half = 0.5 * o.depth;
          double clear = Lanes::shoulder + 0.3 + half;
          if (side < 0 && style.median_barrier) clear = std::max(clear, median_offset + 0.6 + half);
          if (o.kind != ObjectKind::street_light && track.wall_at(o.s, side))
            clear = std::max(clear, wall_offset + 0.8 + half);
          else if (o.kind != ObjectKind::street_light && track.guard_rail_at(o.s, side))
            clear = std::max(clear, guard_rail_offset + 0.5 + half);
          if (o.kind != ObjectKind::field)
            beyond = std::max(beyond, clear);
          else
            beyond = std::max(beyond, Lanes::shoulder + 1.0) + half;
          o.lateral = side * (Lanes::edge + beyond);
          track.road().point(o.s, o.lateral, o.x, o.y);
          o.heading = track.road().pose(o.s).heading;
          out.push_back(o);
        }
      }
    }
  }
}

double scenery_focus_height(const SceneryObject& o) {
  switch (o.kind) {
    case ObjectKind::tree:
      return o.height - 0.8 * o.size;
    case ObjectKind::conifer:
      return 0.45 * o.height;
    case ObjectKind::sign:
      return o.height - 0.6;
    case ObjectKind::building:
      return std::min(o.height * 0.5, 6.0);
    case ObjectKind::street_light:
      return o.height;
    case ObjectKind::pole:
      return o.height * 0.8;
    default:
      return 0.5 * o.height;
  }
}

}  // namespace gd::sim
