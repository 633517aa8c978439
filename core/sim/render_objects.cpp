// The upright things of a view, drawn far to near: roadside objects (trees, conifers, bushes,
// rocks, poles, street lights, signs, buildings with windows), guard rails, walls, the median
// barrier, and the traffic cars seen from behind (body, cabin, glass, lights, plate, wheels).
#include <algorithm>
#include <cmath>

#include "core/sim/render_util.hpp"
#include "core/sim/renderer.hpp"
#include "core/sim/rng.hpp"

namespace gd::sim {

void Renderer::collect_items(const std::vector<Car>& cars) {
  items_.clear();
  strips_.clear();
  const double far = draw_distance();
  for (std::size_t i = 0; i < scenery_.size(); ++i) {
    const SceneryObject& o = scenery_[i];
    if (o.kind == ObjectKind::field) continue;
    const CamPoint c = cam_.to_camera(o.x, o.y, 0);
    const double reach = 0.5 * std::max(o.width, o.depth) + 1.0;
    if (c.z > far || c.z < -reach) continue;
    if (std::fabs(c.x) > 0.6 * std::max(c.z, 0.0) + reach + 4) continue;  // outside the 60 deg view
    items_.push_back({c.z, 0, static_cast<int>(i)});
  }
  const Road& road = track_.road();
  for (std::size_t i = 0; i < cars.size(); ++i) {
    const Car& car = cars[i];
    if (car.s < eye_s_ - 20 || car.s > eye_s_ + far + 10) continue;
    double x, y;
    road.point(car.s, car.lateral, x, y);
    const CamPoint c = cam_.to_camera(x, y, 0);
    if (c.z > far || c.z < -0.5 * car.length) continue;
    items_.push_back({c.z, 1, static_cast<int>(i)});
  }
  const TrackStyle& style = track_.style();
  double s = std::floor(eye_s_ - 3);
  while (s < eye_s_ + far) {
    const double s_next = next_boundary(s, s - eye_s_);
    const double mid = 0.5 * (s + s_next);
    for (int side = -1; side <= 1; side += 2) {
      int kind = -1;
      double lateral = 0;
      if (side < 0 && style.median_barrier) {
        kind = 2;
        lateral = -(Lanes::edge + median_offset);
      } else if (track_.wall_at(mid, side)) {
        kind = 1;
        lateral = side * (Lanes::edge + wall_offset);
      } else if (track_.guard_rail_at(mid, side)) {
        kind = 0;
        lateral = side * (Lanes::edge + guard_rail_offset);
      }
      if (kind < 0) continue;
      double x, y;
      road.point(mid, lateral, x, y);
      const CamPoint c = cam_.to_camera(x, y, 0);
      if (c.z > far || c.z < -0.6 * (s_next - s)) continue;
      strips_.push_back({s, s_next, side, kind});
      items_.push_back({c.z, 2, static_cast<int>(strips_.size() - 1)});
    }
    s = s_next;
  }
  std::sort(items_.begin(), items_.end(), [](const Item& a, const Item& b) {
    if (a.depth != b.depth) return a.depth > b.depth;
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.index < b.index;
  });
}

void Renderer::local_quad(double ox, double oy, double fx, double fy, const double (*p)[3], int tone, PixelClass cls) {
  // Local (forward, right, up) -> world; right = (-fy, fx).
  WorldPoint w[4];
  for (int i = 0; i < 4; ++i) w[i] = {ox + p[i][0] * fx - p[i][1] * fy, oy + p[i][0] * fy + p[i][1] * fx, p[i][2]};
  painter_.fill_world(w, 4, tone, cls);
}

void Renderer::draw_box(double ox, double oy, double fx, double fy, double x0, double x1, double y0, double y1,
                        double z0, double z1, double tone, double z_fog, PixelClass cls, bool shaded) {
  const double ex = cam_.eye_x() - ox, ey = cam_.eye_y() - oy;
  const double lx = ex * fx + ey * fy, ly = -ex * fy + ey * fx, lz = cam_.spec().eye_height;
  auto shade = [&](double nx, double ny, double nz) {
    return shaded ? lit(tone, nx, ny, nz, z_fog) : hazed(tone * light_.exposure, z_fog);
  };
  if (lx < x0) {
    const double q[4][3] = {{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}};
    local_quad(ox, oy, fx, fy, q, shade(-fx, -fy, 0), cls);
  } else if (lx > x1) {
    const double q[4][3] = {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}};
    local_quad(ox, oy, fx, fy, q, shade(fx, fy, 0), cls);
  }
  if (ly < y0) {
    const double q[4][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}};
    local_quad(ox, oy, fx, fy, q, shade(fy, -fx, 0), cls);
  } else if (ly > y1) {
    const double q[4][3] = {{x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}};
    local_quad(ox, oy, fx, fy, q, shade(-fy, fx, 0), cls);
  }
  if (lz > z1) {
    const double q[4][3] = {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
    local_quad(ox, oy, fx, fy, q, shade(0, 0, 1), cls);
  }
}

namespace {
// The sun's side in the image: +1 when the sun lights objects from the right of the view.
double sun_side(const Camera& cam, double sun_x, double sun_y) {
  return (-sun_x * std::sin(cam.heading()) + sun_y * std::cos(cam.heading())) >= 0 ? 1.0 : -1.0;
}
}  // namespace

void Renderer::draw_scenery(const SceneryObject& o, double z) {
  const double zf = std::max(0.5, z);
  const double f = cam_.focal();
  const double ex = light_.exposure;
  const double side_light = sun_side(cam_, sun_[0], sun_[1]);
  const double dark = light_.ambient, bright = light_.ambient + light_.diffuse * 0.8;
  const PixelClass cls = PixelClass::object;
  switch (o.kind) {
    case ObjectKind::tree: {
      const double crown_z = o.height - o.size;
      painter_.billboard(o.x, o.y, 0, crown_z, std::max(0.15, 0.1 * o.size), hazed(48 * dark * ex, zf), cls);
      const CamPoint c = cam_.to_camera(o.x, o.y, crown_z);
      if (c.z < 0.5) return;
      double u, v;
      cam_.image_of(c, u, v);
      const double r = f * o.size / c.z;
      painter_.ellipse(u, v, r, 0.88 * r, hazed(o.tone * dark * ex, zf), cls);
      painter_.ellipse(u + side_light * 0.28 * r, v - 0.22 * r, 0.6 * r, 0.55 * r, hazed(o.tone * bright * ex, zf),
                       cls);
      break;
    }
    case ObjectKind::conifer: {
      painter_.billboard(o.x, o.y, 0, 0.22 * o.height, 0.14, hazed(40 * dark * ex, zf), cls);
      for (int tier = 0; tier < 3; ++tier) {
        const double zb = (0.14 + 0.24 * tier) * o.height;
        const double zt = tier == 2 ? o.height : zb + 0.46 * o.height;
        const double half = o.size * (1.0 - 0.27 * tier);
        const CamPoint b = cam_.to_camera(o.x, o.y, zb), t = cam_.to_camera(o.x, o.y, zt);
        if (b.z < 0.5 || t.z < 0.5) return;
        double ub, vb, ut, vt;
        cam_.image_of(b, ub, vb);
        cam_.image_of(t, ut, vt);
        const double w = f * half / b.z;
        const double left[6] = {ub - w, vb, ub, vb + 0.06 * w, ut, vt};
        const double right[6] = {ub, vb + 0.06 * w, ub + w, vb, ut, vt};
        const int lit_tone = hazed(o.tone * bright * ex, zf), shade_tone = hazed(o.tone * dark * ex, zf);
        painter_.fill_image(left, 3, side_light < 0 ? lit_tone : shade_tone, cls);
        painter_.fill_image(right, 3, side_light > 0 ? lit_tone : shade_tone, cls);
      }
      break;
    }
    case ObjectKind::bush: {
      const CamPoint c = cam_.to_camera(o.x, o.y, 0.45 * o.height);
      if (c.z < 0.5) return;
      double u, v;
      cam_.image_of(c, u, v);
      const double r = f * o.size / c.z;
      painter_.ellipse(u, v, r, 0.55 * r * o.height / o.size + 0.1, hazed(o.tone * dark * ex, zf), cls);
      painter_.ellipse(u + side_light * 0.25 * r, v - 0.15 * r, 0.55 * r, 0.35 * r * o.height / o.size + 0.1,
                       hazed(o.tone * bright * ex, zf), cls);
      break;
    }
    case ObjectKind::rock: {
      const CamPoint b = cam_.to_camera(o.x, o.y, 0), t = cam_.to_camera(o.x, o.y, o.height);
      if (b.z < 0.5) return;
      double ub, vb, ut, vt;
      cam_.image_of(b, ub, vb);
      cam_.image_of(t, ut, vt);
      const double r = f * o.size / b.z, h = vb - vt;
      const double j = 0.15 * ((o.variant & 0xff) / 255.0 - 0.5);
      const double poly_l[8] = {ub - r, vb, ub - 0.75 * r, vb - 0.55 * h, ub + (j - 0.15) * r, vb - h, ub + j * r, vb};
      const double poly_r[8] = {ub + j * r, vb, ub + (j - 0.15) * r, vb - h, ub + 0.55 * r, vb - 0.8 * h, ub + r, vb};
      const int lit_tone = hazed(o.tone * bright * ex, zf), shade_tone = hazed(o.tone * dark * ex, zf);
      painter_.fill_image(poly_l, 4, side_light < 0 ? lit_tone : shade_tone, cls);
      painter_.fill_image(poly_r, 4, side_light > 0 ? lit_tone : shade_tone, cls);
      break;
    }
    case ObjectKind::pole: {
      const int tone = hazed(o.tone * dark * ex, zf);
      painter_.billboard(o.x, o.y, 0, o.height, 0.13, tone, cls);
      // The cross-arm, across the road direction.
      const double rx = -std::sin(o.heading), ry = std::cos(o.heading);
      const double za = o.height - 0.5;
      const WorldPoint arm[4] = {{o.x - 1.1 * rx, o.y - 1.1 * ry, za - 0.08},
                                 {o.x + 1.1 * rx, o.y + 1.1 * ry, za - 0.08},
                                 {o.x + 1.1 * rx, o.y + 1.1 * ry, za + 0.08},
                                 {o.x - 1.1 * rx, o.y - 1.1 * ry, za + 0.08}};
      painter_.fill_world(arm, 4, tone, cls);
      break;
    }
    case ObjectKind::street_light: {
      const int tone = hazed(o.tone * dark * ex, zf);
      painter_.billboard(o.x, o.y, 0, o.height, 0.1, tone, cls);
      const double rx = -std::sin(o.heading), ry = std::cos(o.heading);
      const double reach = -o.side * 2.4;  // towards the road
      const double hx = o.x + reach * rx, hy = o.y + reach * ry, zt = o.height;
      const WorldPoint arm[4] = {
          {o.x, o.y, zt - 0.12}, {hx, hy, zt - 0.12}, {hx, hy, zt + 0.04}, {o.x, o.y, zt + 0.04}};
      painter_.fill_world(arm, 4, tone, cls);
      const WorldPoint lamp[4] = {{hx - 0.35 * rx, hy - 0.35 * ry, zt - 0.28},
                                  {hx + 0.35 * rx, hy + 0.35 * ry, zt - 0.28},
                                  {hx + 0.35 * rx, hy + 0.35 * ry, zt - 0.1},
                                  {hx - 0.35 * rx, hy - 0.35 * ry, zt - 0.1}};
      if (light_.dusk) {
        const CamPoint c = cam_.to_camera(hx, hy, zt - 0.25);
        if (c.z > 0.5) {
          double u, v;
          cam_.image_of(c, u, v);
          const double r = f * 0.9 / c.z;
          painter_.ellipse(u, v, r, 0.8 * r, hazed(0.5 * (light_.sky_horizon + 255), zf), cls);
        }
        painter_.fill_world(lamp, 4, hazed(250, zf * 0.5), cls);
      } else {
        painter_.fill_world(lamp, 4, hazed(o.tone * bright * ex + 30, zf), cls);
      }
      break;
    }
    case ObjectKind::sign: {
      const double rx = -std::sin(o.heading), ry = std::cos(o.heading);
      const double fx = std::cos(o.heading), fy = std::sin(o.heading);
      const double board_h = 0.5 * o.width;
      const double top = std::max(o.height, 1.3 + board_h), bottom = top - board_h;
      const int post = hazed(70 * dark * ex, zf);
      for (double off : {-0.35 * o.width, 0.35 * o.width})
        painter_.billboard(o.x + off * rx, o.y + off * ry, 0, bottom + 0.1, 0.06, post, cls);
      auto board = [&](double inset, int tone) {
        const double hw = 0.5 * o.width - inset;
        const WorldPoint q[4] = {{o.x - hw * rx, o.y - hw * ry, bottom + inset},
                                 {o.x + hw * rx, o.y + hw * ry, bottom + inset},
                                 {o.x + hw * rx, o.y + hw * ry, top - inset},
                                 {o.x - hw * rx, o.y - hw * ry, top - inset}};
        painter_.fill_world(q, 4, tone, cls);
      };
      const bool light_board = o.tone > 150;
      const int face = lit(o.tone, -fx, -fy, 0, zf);
      const int ink = lit(light_board ? 40 : 220, -fx, -fy, 0, zf);
      board(0, ink);
      board(0.08, face);
      if (f * o.width / zf > 14) {
        // Two lines of "text".
        for (int line = 0; line < 2; ++line) {
          const double zc = bottom + board_h * (0.62 - 0.3 * line);
          const double hw = 0.5 * o.width * (0.7 - 0.15 * line);
          const WorldPoint q[4] = {{o.x - hw * rx - 0.05 * fx, o.y - hw * ry - 0.05 * fy, zc - 0.07},
                                   {o.x + hw * rx - 0.05 * fx, o.y + hw * ry - 0.05 * fy, zc - 0.07},
                                   {o.x + hw * rx - 0.05 * fx, o.y + hw * ry - 0.05 * fy, zc + 0.07},
                                   {o.x - hw * rx - 0.05 * fx, o.y - hw * ry - 0.05 * fy, zc + 0.07}};
          painter_.fill_world(q, 4, ink, cls);
        }
      }
      break;
    }
    case ObjectKind::building: {
      const double fx = std::cos(o.heading), fy = std::sin(o.heading);
      const double x0 = -0.5 * o.width, x1 = 0.5 * o.width, y0 = -0.5 * o.depth, y1 = 0.5 * o.depth;
      draw_box(o.x, o.y, fx, fy, x0, x1, y0, y1, 0, o.height, o.tone, zf, cls);
      // Windows on the faces the camera sees, when they are big enough to matter.
      const double floor_h = 3.3, col_w = 3.4;
      if (f * 1.4 / zf < 2.5) break;
      const double ex_ = cam_.eye_x() - o.x, ey_ = cam_.eye_y() - o.y;
      const double lx = ex_ * fx + ey_ * fy, ly = -ex_ * fy + ey_ * fx;
      const int glass = lit(o.tone * 0.5, 0, 0, 0, zf);
      auto windows = [&](bool along, double fixed, double lo, double hi, double out) {
        const int cols = static_cast<int>((hi - lo) / col_w);
        const int floors = static_cast<int>((o.height - 1.0) / floor_h);
        const double start = lo + 0.5 * ((hi - lo) - cols * col_w);
        for (int fl = 0; fl < floors; ++fl) {
          const double za = 1.0 + fl * floor_h + 0.8, zb = za + 1.5;
          for (int col = 0; col < cols; ++col) {
            const double a = start + col * col_w + 0.9, b = a + 1.6;
            int tone = glass;
            if (light_.dusk && (mix64(o.variant * 131u + static_cast<std::uint64_t>(fl * 977 + col)) % 100) < 38)
              tone = hazed(205, zf);
            double q[4][3];
            if (along) {  // a face at y = fixed, spanning x
              const double qq[4][3] = {
                  {a, fixed + out, za}, {b, fixed + out, za}, {b, fixed + out, zb}, {a, fixed + out, zb}};
              std::copy(&qq[0][0], &qq[0][0] + 12, &q[0][0]);
            } else {  // a face at x = fixed, spanning y
              const double qq[4][3] = {
                  {fixed + out, a, za}, {fixed + out, b, za}, {fixed + out, b, zb}, {fixed + out, a, zb}};
              std::copy(&qq[0][0], &qq[0][0] + 12, &q[0][0]);
            }
            local_quad(o.x, o.y, fx, fy, q, tone, cls);
          }
        }
      };
      if (lx < x0) windows(false, x0, y0, y1, -0.03);
      if (ly < y0)
        windows(true, y0, x0, x1, -0.03);
      else if (ly > y1)
        windows(true, y1, x0, x1, 0.03);
      break;
    }
    case ObjectKind::field:
      break;
  }
}

void Renderer::draw_strip(const Strip& st, double z) {
  const Road& road = track_.road();
  const double zf = std::max(0.5, z);
  const Section a = section_at(road, st.s0), b = section_at(road, st.s1);
  const PixelClass cls = PixelClass::object;
  // The face towards the road: its normal points from the strip to the road.
  const Section m = section_at(road, 0.5 * (st.s0 + st.s1));
  const double nx = st.side * m.s, ny = -st.side * m.c;  // -side * right
  if (st.kind == 0) {
    const double l = st.side * (Lanes::edge + guard_rail_offset);
    const WorldPoint q[4] = {at(a, l, 0.45), at(b, l, 0.45), at(b, l, 0.8), at(a, l, 0.8)};
    painter_.fill_world(q, 4, lit(170, nx, ny, 0.3, zf), cls);
    if (zf < 70) {
      for (double ps = std::ceil(st.s0 / 4.0) * 4.0; ps < st.s1; ps += 4.0) {
        const Section p = section_at(road, ps);
        const WorldPoint w = at(p, l + st.side * 0.12);
        painter_.billboard(w.x, w.y, 0, 0.74, 0.06, lit(70, nx, ny, 0, zf), cls);
      }
    }
    const WorldPoint band[4] = {at(a, l, 0.58), at(b, l, 0.58), at(b, l, 0.66), at(a, l, 0.66)};
    painter_.fill_world(band, 4, lit(120, nx, ny, 0, zf), cls);
  } else if (st.kind == 1) {
    const double l = st.side * (Lanes::edge + wall_offset);
    const WorldPoint q[4] = {at(a, l, 0), at(b, l, 0), at(b, l, 3.6), at(a, l, 3.6)};
    painter_.fill_world(q, 4, lit(150, nx, ny, 0, zf), cls);
    const WorldPoint cap[4] = {at(a, l, 3.35), at(b, l, 3.35), at(b, l, 3.6), at(a, l, 3.6)};
    painter_.fill_world(cap, 4, lit(118, nx, ny, 0, zf), cls);
    if (zf < 120) {
      for (double ps = std::ceil(st.s0 / 5.0) * 5.0; ps < st.s1; ps += 5.0) {
        const Section p = section_at(road, ps), p2 = section_at(road, ps + 0.15);
        const WorldPoint j[4] = {at(p, l, 0), at(p2, l, 0), at(p2, l, 3.35), at(p, l, 3.35)};
        painter_.fill_world(j, 4, lit(112, nx, ny, 0, zf), cls);
      }
    }
  } else {
    const double l = -(Lanes::edge + median_offset);
    const WorldPoint q[4] = {at(a, l, 0), at(b, l, 0), at(b, l, 0.82), at(a, l, 0.82)};
    painter_.fill_world(q, 4, lit(150, nx, ny, 0, zf), cls);
    const WorldPoint top[4] = {at(a, l, 0.82), at(b, l, 0.82), at(b, l - 0.3, 0.82), at(a, l - 0.3, 0.82)};
    painter_.fill_world(top, 4, lit(175, 0, 0, 1, zf), cls);
  }
}

void Renderer::draw_car(const Car& c, double z) {
  const Road& road = track_.road();
  const Pose2 p = road.pose(c.s);
  double ox, oy;
  road.point(c.s, c.lateral, ox, oy);
  const double fx = std::cos(p.heading), fy = std::sin(p.heading);
  const double zf = std::max(0.5, z);
  const double L = 0.5 * c.length, W = 0.5 * c.width, H = c.height;
  const PixelClass cls = PixelClass::car;
  const double ex = light_.exposure;
  // Where the eye is in the car's frame decides which faces of the details show.
  const double dx = cam_.eye_x() - ox, dy = cam_.eye_y() - oy;
  const double lx = dx * fx + dy * fy;
  const bool rear_visible = lx < -L;
  auto rear_quad = [&](double x, double ya, double yb, double za, double zb, int tone) {
    const double q[4][3] = {{x, ya, za}, {x, yb, za}, {x, yb, zb}, {x, ya, zb}};
    local_quad(ox, oy, fx, fy, q, tone, cls);
  };
  const int black = hazed(16, zf);
  const bool dusk = light_.dusk;
  if (c.shape == CarShape::truck) {
    // Twin rear wheels on each side and a chassis beam; the road shows between them.
    for (int s = -1; s <= 1; s += 2)
      draw_box(ox, oy, fx, fy, -L + 0.9, -L + 3.2, s > 0 ? W - 0.75 : -W + 0.1, s > 0 ? W - 0.1 : -W + 0.75, 0, 1.0, 20,
               zf, cls, false);
    draw_box(ox, oy, fx, fy, -L + 0.3, L, -0.45, 0.45, 0.55, 1.0, 26, zf, cls, false);
    draw_box(ox, oy, fx, fy, -L, L, -W, W, 1.0, H, c.tone, zf, cls);  // box body
    if (rear_visible) {
      rear_quad(-L - 0.02, -0.03, 0.03, 1.05, H - 0.1, hazed(c.tone * 0.55 * ex, zf));  // door split
      rear_quad(-L - 0.02, -W, W, 1.0, 1.12, hazed(c.tone * 0.5 * ex, zf));             // sill
      rear_quad(-L - 0.05, -W + 0.2, W - 0.2, 0.45, 0.6, hazed(60 * ex, zf));           // under-run bar
      const int tail = dusk ? hazed(245, zf * 0.6) : hazed(70, zf);
      rear_quad(-L - 0.03, -W + 0.1, -W + 0.4, 1.14, 1.3, tail);
      rear_quad(-L - 0.03, W - 0.4, W - 0.1, 1.14, 1.3, tail);
    }
    return;
  }
  const double belt = (c.shape == CarShape::van ? 0.48 : 0.58) * H;
  const double cabin_rear = (c.shape == CarShape::sedan) ? -L + 0.95 : -L + 0.3;
  const double cabin_front = L - (c.shape == CarShape::van ? 0.9 : 1.45);
  draw_box(ox, oy, fx, fy, -L + 0.35, L - 0.35, -W + 0.05, W - 0.05, 0, 0.36, 20, zf, cls, false);  // wheels, underside
  draw_box(ox, oy, fx, fy, -L, L, -W, W, 0.3, belt, c.tone, zf, cls);                               // body
  draw_box(ox, oy, fx, fy, cabin_rear, cabin_front, -W + 0.12, W - 0.12, belt, H, c.tone * 0.96, zf, cls);  // cabin
  const int glass = hazed((dusk ? 20 : 46) * ex + 10, zf);
  if (lx < cabin_rear) rear_quad(cabin_rear - 0.02, -W + 0.24, W - 0.24, belt + 0.07, H - 0.08, glass);
  // Side windows when a side of the cabin shows.
  const double ly = -dx * fy + dy * fx;
  for (int s = -1; s <= 1; s += 2) {
    if (s * ly <= W - 0.12) continue;
    const double y = s * (W - 0.12) + s * 0.02;
    const double q[4][3] = {{cabin_rear + 0.2, y, belt + 0.08},
                            {cabin_front - 0.2, y, belt + 0.08},
                            {cabin_front - 0.2, y, H - 0.08},
                            {cabin_rear + 0.2, y, H - 0.08}};
    local_quad(ox, oy, fx, fy, q, glass, cls);
  }
  if (rear_visible) {
    const int tail = dusk ? hazed(248, zf * 0.6) : hazed(62, zf);
    if (dusk) {
      // Lit tail lights glow a little beyond their lenses.
      for (int s = -1; s <= 1; s += 2) {
        const double ly_light = s * (W - 0.25), lz = belt - 0.12;
        const CamPoint p =
            cam_.to_camera(ox - (L + 0.05) * fx - ly_light * fy, oy - (L + 0.05) * fy + ly_light * fx, lz);
        if (p.z < 0.5) continue;
        double u, v;
        cam_.image_of(p, u, v);
        const double r = cam_.focal() * 0.32 / p.z;
        painter_.ellipse(u, v, r, 0.7 * r, hazed(0.5 * (248 + c.tone * ex), zf * 0.6), cls);
      }
    }
    rear_quad(-L - 0.02, -W + 0.08, -W + 0.42, belt - 0.2, belt - 0.05, tail);
    rear_quad(-L - 0.02, W - 0.42, W - 0.08, belt - 0.2, belt - 0.05, tail);
    rear_quad(-L - 0.02, -0.26, 0.26, 0.4, 0.53, hazed(dusk ? 150 : 205 * ex, zf));  // plate
    rear_quad(-L - 0.03, -W + 0.02, W - 0.02, 0.3, 0.36, black);                     // bumper shadow
  }
}

}  // namespace gd::sim
