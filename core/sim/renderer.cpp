// The frame pipeline of the renderer: background (sky gradient and hazy ground, precomputed),
// clouds, skyline, fields, road and markings, shadows, then the depth-sorted upright things
// (render_objects.cpp), and the average down to the output size.
#include "core/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/sim/render_util.hpp"
#include "core/sim/rng.hpp"

namespace gd::sim {

Renderer::Renderer(const Track& track, int width, int height, const CameraSpec& spec, int supersample)
    : track_(track),
      light_(track.style().light),
      width_(width),
      height_(height),
      ss_(std::max(1, supersample)),
      cam_(width * ss_, height * ss_, spec) {
  sun_[0] = std::cos(light_.sun_elevation) * std::cos(light_.sun_azimuth);
  sun_[1] = std::cos(light_.sun_elevation) * std::sin(light_.sun_azimuth);
  sun_[2] = std::sin(light_.sun_elevation);
  build_background();
  canvas_.create(height * ss_, width * ss_, CV_8UC1);
  scenery_.reserve(1024);
  items_.reserve(2048);
  strips_.reserve(512);
}

double Renderer::fog(double z) const {
  const double x = std::clamp(z / light_.fog_distance, 0.0, 1.0);
  return x * std::sqrt(x);
}

int Renderer::hazed(double tone, double z) const {
  const double f = fog(z);
  return clamp_tone(tone + f * (light_.sky_horizon - tone));
}

double Renderer::face_light(double nx, double ny, double nz) const {
  const double d = nx * sun_[0] + ny * sun_[1] + nz * sun_[2];
  return light_.ambient + light_.diffuse * std::max(0.0, d);
}

int Renderer::lit(double tone, double nx, double ny, double nz, double z) const {
  return hazed(tone * face_light(nx, ny, nz) * light_.exposure, z);
}

void Renderer::build_background() {
  const int w = width_ * ss_, h = height_ * ss_;
  background_.create(h, w, CV_8UC1);
  background_labels_.create(h, w, CV_8UC1);
  const double horizon = cam_.horizon_row();
  for (int r = 0; r < h; ++r) {
    const double v = r + 0.5;
    int tone;
    PixelClass cls;
    if (v < horizon) {
      const double t = std::clamp((horizon - v) / horizon, 0.0, 1.0);
      tone = clamp_tone(light_.sky_horizon + (light_.sky_top - light_.sky_horizon) * std::pow(t, 0.6));
      cls = PixelClass::sky;
    } else {
      const double z = cam_.ground_distance_at_row(v);
      const double near = std::clamp(1.0 - z / 60.0, 0.0, 1.0);
      tone = hazed(light_.ground + near * (light_.ground_near - light_.ground), z);
      cls = PixelClass::ground;
    }
    background_.row(r).setTo(tone);
    background_labels_.row(r).setTo(static_cast<int>(cls));
  }
}

void Renderer::render(const Camera& eye, double eye_s, const std::vector<Car>& cars, cv::Mat& out, cv::Mat* labels) {
  cam_.set_eye(eye.eye_x(), eye.eye_y(), eye.heading());
  eye_s_ = track_.road().project(eye.eye_x(), eye.eye_y(), eye_s).s;
  background_.copyTo(canvas_);
  cv::Mat* lab = nullptr;
  if (labels) {
    background_labels_.copyTo(canvas_labels_);
    lab = &canvas_labels_;
  }
  painter_.begin(&canvas_, lab, &cam_);
  draw_clouds();
  draw_skyline();
  draw_fields();
  draw_road();
  draw_shadows(cars);
  collect_items(cars);
  for (const Item& it : items_) {
    if (it.kind == 0)
      draw_scenery(scenery_[static_cast<std::size_t>(it.index)], it.depth);
    else if (it.kind == 1)
      draw_car(cars[static_cast<std::size_t>(it.index)], it.depth);
    else
      draw_strip(strips_[static_cast<std::size_t>(it.index)], it.depth);
  }
  if (ss_ == 1)
    canvas_.copyTo(out);
  else
    cv::resize(canvas_, out, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
  if (labels) {
    // The class at each output pixel's centre sample.
    labels->create(height_, width_, CV_8UC1);
    for (int r = 0; r < height_; ++r) {
      const std::uint8_t* src = canvas_labels_.ptr<std::uint8_t>(r * ss_ + ss_ / 2);
      std::uint8_t* dst = labels->ptr<std::uint8_t>(r);
      for (int c = 0; c < width_; ++c) dst[c] = src[c * ss_ + ss_ / 2];
    }
  }
}

void Renderer::draw_clouds() {
  for (const Cloud& c : track_.clouds()) {
    double u, v;
    if (!cam_.project_direction(c.azimuth, c.elevation, u, v)) continue;
    const double rx = cam_.focal() * c.width * 0.5, ry = cam_.focal() * c.height * 0.5;
    if (u + 2 * rx < 0 || u - 2 * rx > cam_.width()) continue;
    // Three overlapping flat puffs, the lower one a little darker.
    painter_.ellipse(u, v, rx, ry, c.tone - 6, PixelClass::sky);
    painter_.ellipse(u - 0.35 * rx, v - 0.45 * ry, 0.55 * rx, 0.8 * ry, c.tone, PixelClass::sky);
    painter_.ellipse(u + 0.3 * rx, v - 0.35 * ry, 0.5 * rx, 0.7 * ry, c.tone, PixelClass::sky);
  }
}

void Renderer::draw_skyline() {
  const double half = std::atan(0.5 * cam_.width() / cam_.focal()) + 0.03;
  const double horizon = cam_.horizon_row();
  for (const SkylineProfile& p : track_.skyline()) {
    const std::size_t n = p.azimuth.size();
    if (n < 2) continue;
    // Azimuth of the view's left edge in [0, 2 pi), then walk the profile cyclically.
    double a0 = std::fmod(cam_.heading() - half, 2 * M_PI);
    if (a0 < 0) a0 += 2 * M_PI;
    const double span = 2 * half;
    std::size_t k =
        static_cast<std::size_t>(std::upper_bound(p.azimuth.begin(), p.azimuth.end(), a0) - p.azimuth.begin());
    k = (k + n - 1) % n;  // the point at or before a0
    double wrap = (p.azimuth[k] > a0) ? -2 * M_PI : 0;
    uv_.clear();
    double first_u = 0, last_u = 0;
    bool started = false;
    for (std::size_t steps = 0; steps < n + 2; ++steps) {
      const double az = p.azimuth[k] + wrap;
      double u, v;
      if (cam_.project_direction(az, p.elevation[k], u, v)) {
        if (!started) {
          first_u = u;
          started = true;
        }
        uv_.push_back(u);
        uv_.push_back(v);
        last_u = u;
      }
      if (az > a0 + span) break;
      if (++k == n) {
        k = 0;
        wrap += 2 * M_PI;
      }
    }
    if (uv_.size() < 4) continue;
    uv_.push_back(last_u);
    uv_.push_back(horizon + 1);
    uv_.push_back(first_u);
    uv_.push_back(horizon + 1);
    const int tone = clamp_tone(p.style.tone + p.style.haze * (light_.sky_horizon - p.style.tone));
    painter_.fill_image_nonconvex(uv_, tone, PixelClass::skyline);
  }
}

void Renderer::draw_fields() {
  const double d = draw_distance();
  scenery_between(track_, eye_s_ - 60, eye_s_ + d, scenery_);
  const Road& road = track_.road();
  for (const SceneryObject& o : scenery_) {
    if (o.kind != ObjectKind::field) continue;
    const CamPoint c = cam_.to_camera(o.x, o.y, 0);
    if (c.z > d || c.z < -o.width) continue;
    const double s0 = o.s - 0.5 * o.width, s1 = o.s + 0.5 * o.width;
    const double l0 = o.lateral - 0.5 * o.depth, l1 = o.lateral + 0.5 * o.depth;
    const Section a = section_at(road, s0), b = section_at(road, s1);
    const WorldPoint quad[4] = {at(a, l0), at(b, l0), at(b, l1), at(a, l1)};
    painter_.fill_world(quad, 4, hazed(o.tone, std::max(1.0, c.z)), PixelClass::ground);
  }
}

void Renderer::draw_road() {
  const Road& road = track_.road();
  const double far = draw_distance();
  const double paved = Lanes::edge + Lanes::shoulder;
  const double lw = Lanes::line_width;
  // Section boundaries near to far, then the quads far to near; each quad reaches into the farther
  // one so that no pixel row falls between two fills (far sections are thinner than a row).
  bounds_.clear();
  double s = std::floor(eye_s_ - 3);
  bounds_.push_back(s);
  while (s < eye_s_ + far) {
    s = next_boundary(s, s - eye_s_);
    bounds_.push_back(s);
  }
  // One layer at a time (shoulders, lanes, wheel tracks, edge lines), so that the rows where a
  // quad of one layer ends can never show a lower layer through a higher one.
  for (int layer = 0; layer < 4; ++layer) {
    for (std::size_t i = bounds_.size() - 1; i-- > 0;) {
      const double s0 = bounds_[i], s1 = bounds_[i + 1];
      if (layer == 2 && (light_.tire_track == 0 || s0 - eye_s_ > 140)) continue;
      const Section mid = section_at(road, 0.5 * (s0 + s1));
      const double z = std::max(0.5, cam_.to_camera(mid.x, mid.y, 0).z);
      // Reach at least two pixel rows into the farther quad: a row spans about z^2 / (f h) metres.
      const double reach = std::min(0.5 * z, 0.3 * (s1 - s0) + 2.0 * z * z / (cam_.focal() * cam_.spec().eye_height));
      const Section a = section_at(road, s0), b = section_at(road, s1 + reach);
      Rng block(hash_key(
          {track_.style().seed, 0xb10c, static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(s0 / 32)))}));
      const double road_tone = light_.road + light_.road_block_amplitude * (2 * block.uniform() - 1);
      if (layer == 0) {
        const WorldPoint q[4] = {at(a, -paved), at(b, -paved), at(b, paved), at(a, paved)};
        painter_.fill_world(q, 4, hazed(light_.shoulder, z), PixelClass::road);
      } else if (layer == 1) {
        const WorldPoint q[4] = {at(a, -Lanes::edge), at(b, -Lanes::edge), at(b, Lanes::edge), at(a, Lanes::edge)};
        painter_.fill_world(q, 4, hazed(road_tone, z), PixelClass::road);
      } else if (layer == 2) {
        const int tone = hazed(road_tone + light_.tire_track, z);
        for (int lane = 0; lane < Lanes::count; ++lane) {
          for (double off : {-0.8, 0.8}) {
            const double l = Lanes::centre(lane) + off;
            const WorldPoint q[4] = {at(a, l - 0.25), at(b, l - 0.25), at(b, l + 0.25), at(a, l + 0.25)};
            painter_.fill_world(q, 4, tone, PixelClass::road);
          }
        }
      } else {
        const int mark = hazed(light_.marking, z);
        for (double e : {-Lanes::edge, Lanes::edge}) {
          const WorldPoint q[4] = {at(a, e - 0.5 * lw), at(b, e - 0.5 * lw), at(b, e + 0.5 * lw), at(a, e + 0.5 * lw)};
          painter_.fill_world(q, 4, mark, PixelClass::marking);
        }
      }
    }
  }
  // Transverse joints of a concrete road.
  if (light_.concrete_joints) {
    for (double js = std::ceil(eye_s_ / 6.0) * 6.0; js < eye_s_ + 90; js += 6.0) {
      const Section p = section_at(road, js), q = section_at(road, js + 0.12);
      const double z = std::max(0.5, cam_.to_camera(p.x, p.y, 0).z);
      const WorldPoint quad[4] = {at(p, -Lanes::edge), at(q, -Lanes::edge), at(q, Lanes::edge), at(p, Lanes::edge)};
      painter_.fill_world(quad, 4, hazed(light_.road - 14, z), PixelClass::road);
    }
  }
  // Dashed lane lines: 4 m dashes every 12 m, anchored to the road.
  const double dash = 4.0, period = 12.0;
  const double dash_far = std::min(far, 360.0);
  for (double ds = std::floor((eye_s_ - 3) / period) * period; ds < eye_s_ + dash_far; ds += period) {
    const Section p = section_at(road, ds), q = section_at(road, ds + dash);
    const double z = std::max(0.5, cam_.to_camera(p.x, p.y, 0).z);
    const int mark = hazed(light_.marking, z);
    for (double l : {-0.5 * Lanes::width, 0.5 * Lanes::width}) {
      const WorldPoint quad[4] = {at(p, l - 0.5 * lw), at(q, l - 0.5 * lw), at(q, l + 0.5 * lw), at(p, l + 0.5 * lw)};
      painter_.fill_world(quad, 4, mark, PixelClass::marking);
    }
  }
}

void Renderer::draw_shadows(const std::vector<Car>& cars) {
  const Road& road = track_.road();
  const double far = draw_distance();
  // The shadow leans away from the sun a little; under overcast skies it is a soft dark patch.
  for (const Car& c : cars) {
    if (c.s < eye_s_ - 10 || c.s > eye_s_ + far) continue;
    const double hl = 0.5 * c.length + 0.25, hw = 0.5 * c.width + 0.2;
    const Section p = section_at(road, c.s - hl), q = section_at(road, c.s + hl);
    const double z = cam_.to_camera(p.x, p.y, 0).z;
    if (z > far) continue;
    const double dark = 0.45 + 0.25 * (1.0 - std::min(1.0, light_.diffuse * 2));
    const WorldPoint quad[4] = {at(p, c.lateral - hw), at(q, c.lateral - hw), at(q, c.lateral + hw),
                                at(p, c.lateral + hw)};
    painter_.fill_world(quad, 4, hazed(light_.road * dark, std::max(0.5, z)), PixelClass::road);
  }
}

}  // namespace gd::sim
