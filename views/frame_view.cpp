#include "views/frame_view.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "views/palette.hpp"

namespace gd::ui {

Rect frame_image_rect(Rect r, int iw, int ih, bool half) {
  if (iw <= 0 || ih <= 0 || r.empty()) return {r.x, r.y, 0, 0};
  const double rows_per_cell = half ? 2.0 : 1.0;
  // Terminal cells are about twice as tall as wide: a half-block pixel is square, a full cell is 1:2.
  double scale = std::min(static_cast<double>(r.w) / iw, r.h * rows_per_cell / (half ? ih : ih * 0.5));
  int w = std::max(1, static_cast<int>(std::floor(iw * scale)));
  int h = std::max(1, static_cast<int>(std::floor((half ? ih : ih * 0.5) * scale / rows_per_cell)));
  return {r.x + (r.w - w) / 2, r.y, w, h};  // top-aligned: the legend sits right below
}

namespace {

// A map resized to w x h and scaled to max 1.
cv::Mat unit_map(const cv::Mat& m, int w, int h) {
  if (m.empty()) return {};
  cv::Mat out;
  cv::resize(m, out, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  double mx = 0;
  cv::minMaxLoc(out, nullptr, &mx);
  if (mx > 0) out *= 1.0 / mx;
  return out;
}

void draw_centered(Canvas& c, Rect r, const std::string& text, Style st) {
  int w = display_width(text);
  c.text(r.x + std::max(0, (r.w - w) / 2), r.y + r.h / 2, text, st, r.w);
}

}  // namespace

void draw_frame_view(Canvas& c, Rect r, const AppState& s) {
  if (r.empty()) return;
  const FrameContent& f = s.frame;
  Style dim{palette::mid_gray, -1};
  // A bad frame says why on its first row (docs/review-tui.md, "Bad data"); its image, when it has
  // one, is drawn below.
  if (!f.bad_reason.empty()) {
    // Two rows at most, broken at a space: the reason's end (what was found) is its point.
    std::string text = "bad frame: " + f.bad_reason, rest;
    if (display_width(text) > r.w && r.h > 3) {
      std::size_t cut = text.rfind(' ', static_cast<std::size_t>(std::max(1, r.w)));
      if (cut == std::string::npos || cut == 0) cut = static_cast<std::size_t>(r.w);
      rest = text.substr(cut + (text[cut] == ' ' ? 1 : 0));
      text.resize(cut);
    }
    for (const std::string* line : {&text, &rest}) {
      if (line->empty()) continue;
      c.text(r.x, r.y, *line, {palette::white, palette::vermillion, true}, r.w);
      r = {r.x, r.y + 1, r.w, r.h - 1};
    }
    if (r.empty()) return;
  }
  if (f.image.empty()) {
    draw_centered(c, r, f.image_error.empty() ? "no image" : f.image_error,
                  f.image_error.empty() ? dim : Style{palette::vermillion, -1});
    return;
  }
  const bool half = c.unicode() && c.colors() >= 256;
  Rect area{r.x, r.y, r.w, r.h - 1};
  Rect img = frame_image_rect(area, f.image.cols, f.image.rows, half);
  if (img.empty()) return;
  Rect legend_row{r.x, img.y + img.h, r.w, 1};
  const int pw = img.w, ph = half ? img.h * 2 : img.h;

  cv::Mat small;
  cv::resize(f.image, small, cv::Size(pw, ph), 0, 0, cv::INTER_AREA);
  cv::Mat gray = small;
  if (small.channels() == 3) cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  const Overlays& ov = s.overlays;
  cv::Mat heat = ov.heat ? unit_map(f.real_gaze, pw, ph) : cv::Mat();
  cv::Mat est = ov.outline ? unit_map(f.estimated_gaze, pw, ph) : cv::Mat();

  // Pixel colours (xterm-256) or, without colours, marks over the luminance ramp.
  std::vector<std::int16_t> colour(static_cast<std::size_t>(pw * ph));
  std::vector<char> mark(static_cast<std::size_t>(pw * ph), 0);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      int g = gray.at<uchar>(y, x);
      std::int16_t col;
      if (small.channels() == 3) {
        const auto& p = small.at<cv::Vec3b>(y, x);
        col = palette::xterm_from_rgb(p[2], p[1], p[0]);
      } else {
        col = palette::xterm_gray(g);
      }
      float w = heat.empty() ? 0.f : heat.at<float>(y, x);
      if (w > 0.2f) {
        col = palette::heat_tint(g, static_cast<float>(ov.opacity) * (0.15f + 0.55f * w));
        if (w > 0.5f) mark[static_cast<std::size_t>(y * pw + x)] = '~';  // marks are outside the ramp
      }
      colour[static_cast<std::size_t>(y * pw + x)] = col;
    }
  if (!est.empty()) {
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        if (est.at<float>(y, x) < 0.5f) continue;
        bool edge = x == 0 || y == 0 || x == pw - 1 || y == ph - 1 || est.at<float>(y, x - 1) < 0.5f ||
                    est.at<float>(y, x + 1) < 0.5f || est.at<float>(y - 1, x) < 0.5f || est.at<float>(y + 1, x) < 0.5f;
        if (edge) {
          colour[static_cast<std::size_t>(y * pw + x)] = palette::bluish_green;
          mark[static_cast<std::size_t>(y * pw + x)] = '&';
        }
      }
  }
  // The trail: older samples fade; the newest is the brightest.
  const std::size_t n = f.trail.size();
  for (std::size_t i = 0; i < n && ov.trail; ++i) {
    int x = static_cast<int>(f.trail[i].x * pw), y = static_cast<int>(f.trail[i].y * ph);
    if (x < 0 || y < 0 || x >= pw || y >= ph) continue;
    double age = n > 1 ? static_cast<double>(n - 1 - i) / static_cast<double>(n - 1) : 0.0;
    colour[static_cast<std::size_t>(y * pw + x)] = age < 0.2   ? palette::white
                                                   : age < 0.6 ? palette::light_gray
                                                               : palette::mid_gray;
    mark[static_cast<std::size_t>(y * pw + x)] = i + 1 == n ? 'O' : 'o';
  }

  if (half) {
    for (int cy = 0; cy < img.h; ++cy)
      for (int cx = 0; cx < img.w; ++cx) {
        Style st{colour[static_cast<std::size_t>(2 * cy * pw + cx)],
                 colour[static_cast<std::size_t>((2 * cy + 1) * pw + cx)]};
        c.put(img.x + cx, img.y + cy, U'▀', st);
      }
  } else {
    static const char* ramp = " .:-=+*#%@";
    for (int cy = 0; cy < img.h; ++cy)
      for (int cx = 0; cx < img.w; ++cx) {
        std::size_t i = static_cast<std::size_t>(cy * pw + cx);
        char ch = mark[i] ? mark[i] : ramp[gray.at<uchar>(cy, cx) * 9 / 255];
        c.put(img.x + cx, img.y + cy, static_cast<char32_t>(ch), {});
      }
  }
  // Legend under the image.
  int x = img.x;
  auto item = [&](const std::string& sym, Style st, const std::string& label) {
    x += c.text(x, legend_row.y, sym, st);
    x += c.text(x, legend_row.y, " " + label + "  ", dim);
  };
  // The trail's sample count, said in full when the row has room for it (a clipped "trail 0.5 s"
  // would read as a count).
  const std::string samples = std::to_string(n) + (n == 1 ? " sample" : " samples");
  auto trail_label = [&](const std::string& name) {
    const std::string full = name + " 0.5 s: " + samples;
    const int used = x - legend_row.x + 2;  // the symbol and its space
    return used + static_cast<int>(full.size()) <= legend_row.w ? full : name + " " + std::to_string(n);
  };
  // An overlay turned off says so (m, n, t turn them back on).
  auto state_of = [](bool on, bool empty, const std::string& name) {
    return empty ? name + ": n/a" : on ? name : name + ": off";
  };
  const DriveState* drive = s.drive();
  std::string heat_name = drive && drive->synthetic_gaze ? "real gaze (synthetic)" : "real gaze";
  if (ov.opacity < 1.0) heat_name += " " + std::to_string(static_cast<int>(std::lround(ov.opacity * 100))) + "%";
  if (half) {
    item("█", {palette::heat_tint(100, 0.8f), -1}, state_of(ov.heat, f.real_gaze.empty(), heat_name));
    item("█", {palette::bluish_green, -1}, state_of(ov.outline, f.estimated_gaze.empty(), "estimated"));
    item("█", {palette::white, -1}, ov.trail ? trail_label("gaze trail") : "gaze trail: off");
  } else {
    item("~", {}, state_of(ov.heat, f.real_gaze.empty(), heat_name));
    item("&", {}, state_of(ov.outline, f.estimated_gaze.empty(), "estimated"));
    item("o", {}, ov.trail ? trail_label("trail") : "trail: off");
  }
}

}  // namespace gd::ui
