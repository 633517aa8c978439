#include "core/sim/track.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/rng.hpp"
#include "core/sim/sim_math.hpp"

namespace gd::sim {

namespace {

std::vector<SkylineProfile> make_skyline(const TrackStyle& style) {
  std::vector<SkylineProfile> out;
  int layer_index = 0;
  for (const SkylineLayer& layer : style.skyline) {
    Rng rng(hash_key({style.seed, 0x5c1e, static_cast<std::uint64_t>(layer_index++)}));
    SkylineProfile p;
    p.style = layer;
    const double top = layer.max_elevation_deg * deg;
    auto push = [&](double az, double el) {
      p.azimuth.push_back(az);
      p.elevation.push_back(std::max(0.0, el));
    };
    switch (layer.kind) {
      case SkylineKind::hills:
      case SkylineKind::mountains: {
        // A sum of periodic waves; mountains use folded (ridged) waves for sharp peaks.
        const bool ridged = layer.kind == SkylineKind::mountains;
        double freq[5], phase[5], amp[5];
        for (int k = 0; k < 5; ++k) {
          freq[k] = rng.uniform_int(2 + 2 * k, 5 + 4 * k);
          phase[k] = rng.uniform(0, 2 * M_PI);
          amp[k] = 1.0 / (1.0 + k * (ridged ? 0.6 : 1.2));
        }
        const int n = ridged ? 1440 : 720;
        for (int i = 0; i < n; ++i) {
          const double az = 2 * M_PI * i / n;
          double v = 0, norm = 0;
          for (int k = 0; k < 5; ++k) {
            const double w = std::sin(freq[k] * az + phase[k]);
            v += amp[k] * (ridged ? 1.0 - 2.0 * std::fabs(w) : w);
            norm += amp[k];
          }
          v = 0.5 + 0.5 * v / norm;  // 0..1
          push(az, top * (ridged ? 0.15 + 0.85 * v * v : 0.25 + 0.75 * v));
        }
        break;
      }
      case SkylineKind::treeline: {
        double az = 0, level = 0.7;
        while (az < 2 * M_PI) {
          level = std::clamp(level + rng.normal(0, 0.08), 0.35, 1.0);
          const bool gap = rng.chance(0.04);
          const double w = rng.uniform(0.25, 0.7) * deg;
          push(az, gap ? 0.05 * top : top * level * rng.uniform(0.75, 1.0));
          push(az + 0.5 * w, gap ? 0.05 * top : top * level);
          az += w;
        }
        break;
      }
      case SkylineKind::city: {
        double az = 0;
        while (az < 2 * M_PI) {
          // Clusters: a slow wave decides how tall the blocks around this azimuth are.
          const double cluster = 0.5 + 0.5 * std::sin(3 * az + static_cast<double>(layer_index));
          const double w = rng.uniform(0.4, 2.4) * deg;
          double h = rng.chance(0.12) ? 0.06 : rng.uniform(0.15, 0.55) + 0.45 * cluster * rng.uniform();
          if (rng.chance(0.06)) h = std::min(1.0, h * 1.6);  // a tower
          push(az, h * top);
          push(az + w, h * top);
          az += w;
        }
        break;
      }
      case SkylineKind::mesas: {
        double az = 0;
        while (az < 2 * M_PI) {
          const double flat = rng.uniform(6, 28) * deg;
          push(az, 0.04 * top);
          az += flat;
          const double rise = rng.uniform(0.5, 1.4) * deg, width = rng.uniform(3, 14) * deg;
          const double h = rng.uniform(0.55, 1.0) * top;
          push(az, 0.04 * top);
          push(az + rise, h);
          push(az + rise + width * 0.4, h * rng.uniform(0.97, 1.0));
          push(az + rise + width, h);
          push(az + 2 * rise + width, 0.04 * top);
          az += 2 * rise + width;
        }
        break;
      }
    }
    // Keep the profile inside [0, 2 pi) so lookups can wrap.
    while (!p.azimuth.empty() && p.azimuth.back() >= 2 * M_PI) {
      p.azimuth.pop_back();
      p.elevation.pop_back();
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<Cloud> make_clouds(const TrackStyle& style) {
  Rng rng(hash_key({style.seed, 0xc10d}));
  std::vector<Cloud> out;
  for (int i = 0; i < style.light.clouds; ++i) {
    Cloud c;
    c.azimuth = rng.uniform(0, 2 * M_PI);
    c.elevation = rng.uniform(4, 11) * deg;
    c.width = rng.uniform(5, 13) * deg;
    c.height = c.width * rng.uniform(0.14, 0.26);
    c.tone = style.light.cloud_tone - rng.uniform_int(0, 10);
    out.push_back(c);
  }
  return out;
}

}  // namespace

std::vector<CurvatureSegment> make_profile(const TrackStyle& style, double length) {
  const GeometryStyle& g = style.geometry;
  Rng rng(hash_key({style.seed, 0x9e0}));
  std::vector<CurvatureSegment> out;
  double s = 0;
  out.push_back({g.first_straight, 0, 0});
  s += g.first_straight;
  int sign = rng.chance(0.5) ? 1 : -1;
  while (s < length) {
    const double radius = rng.uniform(g.radius_min, g.radius_max);
    const double k = sign / radius;
    const double tin = rng.uniform(g.transition_min, g.transition_max);
    const double arc = rng.uniform(g.arc_min, g.arc_max);
    const double tout = rng.uniform(g.transition_min, g.transition_max);
    out.push_back({tin, 0, k});
    out.push_back({arc, k, k});
    out.push_back({tout, k, 0});
    s += tin + arc + tout;
    if (rng.chance(g.reverse_probability)) {
      sign = -sign;  // an S-bend: the next curve starts right away
    } else {
      const double straight = rng.uniform(g.straight_min, g.straight_max);
      out.push_back({straight, 0, 0});
      s += straight;
      sign = rng.chance(0.5) ? 1 : -1;
    }
  }
  return out;
}

Track::Track(const TrackStyle& style, double length)
    : style_(style),
      profile_(make_profile(style, length)),
      road_(profile_),
      skyline_(make_skyline(style)),
      clouds_(make_clouds(style)) {}

std::shared_ptr<const Track> Track::make(const std::string& name, double length) {
  return std::make_shared<const Track>(track_style(name), length);
}

bool Track::guard_rail_at(double s, int side) const {
  if (style_.guard_rail_fraction <= 0) return false;
  const auto zone = static_cast<std::int64_t>(std::floor(s / 200.0));
  Rng rng(hash_key({style_.seed, 0x9a7d, static_cast<std::uint64_t>(zone), static_cast<std::uint64_t>(side + 2)}));
  return rng.uniform() < style_.guard_rail_fraction;
}

bool Track::wall_at(double s, int side) const {
  if (style_.wall_fraction <= 0) return false;
  const auto zone = static_cast<std::int64_t>(std::floor(s / 200.0));
  Rng rng(hash_key({style_.seed, 0x3a11, static_cast<std::uint64_t>(zone), static_cast<std::uint64_t>(side + 2)}));
  return rng.uniform() < style_.wall_fraction;
}

}  // namespace gd::sim
