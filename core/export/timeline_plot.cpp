#include "core/export/timeline_plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/export/export_style.hpp"
#include "core/util/format.hpp"

namespace gd {

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo)) return {lo};
  double raw = (hi - lo) / std::max(1, count);
  double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) {
      step = m * mag;
      break;
    }
  std::vector<double> out;
  // Integer multiples of the step, rounded at 1e-12: no drift from repeated addition.
  for (long k = static_cast<long>(std::ceil(lo / step - 1e-9)); k * step <= hi + step * 1e-9; ++k)
    out.push_back(std::round(static_cast<double>(k) * step * 1e12) / 1e12);
  return out;
}

namespace {

using Panel = style::PlotArea;  // the plot area, inside the axes
using style::tick_label;

// A rotated axis label, centred on the panel's height, with its left edge at x.
void vertical_label(cv::Mat& img, const Panel& p, const std::string& label, int x, const cv::Scalar& colour) {
  int w = style::text_width(label, 0.48) + 8;
  cv::Mat lab(22, w, CV_8UC3, style::white);
  style::text(lab, label, {4, 16}, 0.48, colour);
  cv::Mat rot;
  cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  x = std::max(0, x);
  int y = p.r.y + std::max(0, (p.r.height - rot.rows) / 2);
  if (y + rot.rows <= img.rows && x + rot.cols <= img.cols) rot.copyTo(img(cv::Rect(x, y, rot.cols, rot.rows)));
}

// Ticks and a label on the panel's right edge, for a second series on its own scale (CC beside KL).
void right_axis(cv::Mat& img, const Panel& p, const std::string& label, const cv::Scalar& colour) {
  auto yt = nice_ticks(p.y0, p.y1, 4);
  double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  const int xr = p.r.x + p.r.width;
  for (double v : yt) {
    int y = p.py(v);
    cv::line(img, {xr, y}, {xr + 4, y}, colour, 1);
    style::text(img, tick_label(v, ystep), {xr + 8, y + 5}, 0.42, colour);
  }
  vertical_label(img, p, label, xr + 40, colour);
}

void axes(cv::Mat& img, const Panel& p, const std::string& ylabel, bool xlabels) {
  cv::rectangle(img, p.r, style::gray, 1);
  auto yt = nice_ticks(p.y0, p.y1, 4);
  double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double v : yt) {
    int y = p.py(v);
    cv::line(img, {p.r.x - 4, y}, {p.r.x, y}, style::black, 1);
    cv::line(img, {p.r.x + 1, y}, {p.r.x + p.r.width - 1, y}, style::light_gray, 1);
    std::string s = tick_label(v, ystep);
    style::text(img, s, {p.r.x - 8 - style::text_width(s, 0.42), y + 5}, 0.42, style::black);
  }
  vertical_label(img, p, ylabel, p.r.x - 78, style::black);
  auto xt = nice_ticks(p.x0, p.x1, 10);
  double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  for (double v : xt) {
    int x2 = p.px(v);
    cv::line(img, {x2, p.r.y + p.r.height}, {x2, p.r.y + p.r.height + 4}, style::black, 1);
    cv::line(img, {x2, p.r.y + 1}, {x2, p.r.y + p.r.height - 1}, cv::Scalar(235, 235, 235), 1);
    if (xlabels) {
      std::string s = tick_label(v, xstep);
      style::text(img, s, {x2 - style::text_width(s, 0.42) / 2, p.r.y + p.r.height + 20}, 0.42, style::black);
    }
  }
}

void shade_segments(cv::Mat& img, const Panel& p, const TimelineData& d) {
  const long n = static_cast<long>(d.t.size());
  for (const auto& s : d.segments) {
    long a = std::max(s.start, d.first_frame) - d.first_frame, b = std::min(s.end, d.first_frame + n) - d.first_frame;
    if (b <= a) continue;
    double dt = n > 1 ? (d.t.back() - d.t.front()) / static_cast<double>(n - 1) : 0.1;
    int xa = p.px(d.t[static_cast<std::size_t>(a)] - dt / 2), xb = p.px(d.t[static_cast<std::size_t>(b - 1)] + dt / 2);
    style::blend_rect(img, {xa, p.r.y + 1, std::max(1, xb - xa), p.r.height - 1},
                      s.kind == SegmentKind::overtake ? style::orange : style::reddish_purple, 0.22);
  }
}

// A polyline through the finite values; NaN breaks it.
void series(cv::Mat& img, const Panel& p, const std::vector<double>& t, const std::vector<double>& v,
            const cv::Scalar& c, int thick = 2) {
  std::vector<cv::Point> run;
  auto flush = [&] {
    if (run.size() == 1)
      cv::circle(img, run[0], thick, c, cv::FILLED, cv::LINE_AA);
    else if (run.size() > 1)
      cv::polylines(img, std::vector<std::vector<cv::Point>>{run}, false, c, thick, cv::LINE_AA);
    run.clear();
  };
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::isnan(v[i])) {
      flush();
      continue;
    }
    run.push_back({p.px(t[i]), p.py(std::clamp(v[i], p.y0, p.y1))});
  }
  flush();
}

// The MC mean +-1 sigma band of one model.
void band(cv::Mat& img, const Panel& p, const std::vector<double>& t, const std::vector<double>& mean,
          const std::vector<double>& var, const cv::Scalar& colour) {
  if (mean.size() != t.size() || var.size() != t.size()) return;
  cv::Mat layer = img.clone();
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    double m0 = mean[i], m1 = mean[i + 1], v0 = var[i], v1 = var[i + 1];
    if (std::isnan(m0) || std::isnan(m1) || std::isnan(v0) || std::isnan(v1)) continue;
    double s0 = std::sqrt(std::max(0.0, v0)), s1 = std::sqrt(std::max(0.0, v1));
    std::vector<cv::Point> q = {{p.px(t[i]), p.py(std::clamp(m0 + s0, p.y0, p.y1))},
                                {p.px(t[i + 1]), p.py(std::clamp(m1 + s1, p.y0, p.y1))},
                                {p.px(t[i + 1]), p.py(std::clamp(m1 - s1, p.y0, p.y1))},
                                {p.px(t[i]), p.py(std::clamp(m0 - s0, p.y0, p.y1))}};
    cv::fillConvexPoly(layer, q, colour, cv::LINE_AA);
  }
  cv::addWeighted(layer, 0.25, img, 0.75, 0, img);
}

std::pair<double, double> range_of(std::initializer_list<const std::vector<double>*> vs, double lo, double hi) {
  bool any = false;
  for (const auto* v : vs)
    for (double x : *v)
      if (std::isfinite(x)) {
        lo = any ? std::min(lo, x) : x;
        hi = any ? std::max(hi, x) : x;
        any = true;
      }
  if (!any) return {0, 1};
  if (hi - lo < 1e-9) {
    lo -= 1;
    hi += 1;
  }
  double pad = 0.06 * (hi - lo);
  return {lo - pad, hi + pad};
}

struct LegendItem {
  cv::Scalar colour;
  std::string text;
  bool area = false;  // a shaded box (bands, segments) instead of a line
};

int legend_item_width(const LegendItem& it) { return 32 + style::text_width(it.text, 0.46) + 22; }

// The legend from x0 on, in rows of at most `width` pixels; returns the number of rows.
int legend_rows(const std::vector<LegendItem>& items, int x0, int width) {
  int rows = 1, x = x0;
  for (const auto& it : items) {
    if (x > x0 && x + legend_item_width(it) - 22 > x0 + width) {
      ++rows;
      x = x0;
    }
    x += legend_item_width(it);
  }
  return rows;
}

void draw_legend(cv::Mat& img, const std::vector<LegendItem>& items, int x0, int y, int width) {
  int x = x0;
  for (const auto& it : items) {
    if (x > x0 && x + legend_item_width(it) - 22 > x0 + width) {
      x = x0;
      y += 20;
    }
    if (it.area)
      style::blend_rect(img, {x, y - 10, 26, 12}, it.colour, 0.35);
    else
      cv::line(img, {x, y - 4}, {x + 26, y - 4}, it.colour, 3, cv::LINE_AA);
    style::text(img, it.text, {x + 32, y}, 0.46, style::black);
    x += legend_item_width(it);
  }
}

bool all_nan(const std::vector<double>& v) {
  return std::none_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// What the legend names: one model, or models A and B each with its prediction, band and variance.
std::vector<LegendItem> legend_items(const TimelineData& d) {
  auto na = [](const std::vector<double>& v, const std::string& name) { return all_nan(v) ? name + ": n/a" : name; };
  std::vector<LegendItem> items = {{style::sky_blue, "human steering"}};
  if (d.compared()) {
    const std::string a = "A " + (d.model_a.empty() ? std::string("model") : d.model_a), b = "B " + d.model_b;
    items.push_back({style::vermillion, na(d.predicted, a)});
    items.push_back({style::vermillion, "A MC +-1 sigma", true});
    items.push_back({style::blue, na(d.predicted_b, b)});
    items.push_back({style::blue, "B MC +-1 sigma", true});
    items.push_back({style::vermillion, na(d.mc_var, "MC variance A")});
    items.push_back({style::blue, na(d.mc_var_b, "MC variance B")});
  } else {
    items.push_back({style::vermillion, na(d.predicted, "predicted")});
    items.push_back({style::vermillion, "MC mean +-1 sigma", true});
    items.push_back({style::blue, na(d.mc_var, "MC variance")});
  }
  items.push_back({style::bluish_green, all_nan(d.kl)      ? "KL: n/a"
                                        : d.synthetic_gaze ? "KL (est. vs real, synthetic pairing)"
                                                           : "KL (est. vs real)"});
  items.push_back({style::black, all_nan(d.cc) ? "CC: n/a" : "CC (right axis)"});
  items.push_back({style::orange, "overtake", true});
  items.push_back({style::reddish_purple, "exclude", true});
  return items;
}

}  // namespace

cv::Mat render_timeline(const TimelineData& d, cv::Size size) {
  cv::Mat img(size, CV_8UC3, style::white);
  // The legend wraps on narrow images; the plots start below it.
  const std::vector<LegendItem> legend = legend_items(d);
  const int left = 100, right = 70, bottom = 50, gap = 42;  // right: the CC axis
  const int w = size.width - left - right;
  const int legend_w = size.width - left - 10;
  const int top = 70 + 20 * (legend_rows(legend, left, legend_w) - 1);
  const int h = size.height - top - bottom - 2 * gap;
  const int h1 = h * 45 / 100, h2 = h * 25 / 100, h3 = h - h1 - h2;
  double x0 = d.t.empty() ? 0 : d.t.front(), x1 = d.t.empty() ? 1 : d.t.back();
  if (x1 <= x0) x1 = x0 + 1;
  style::text(img, d.title, {left, 28}, 0.75, style::black, 2);
  if (d.synthetic_gaze) {
    const std::string note = "real gaze: synthetic pairing (from another recording)";
    style::text(img, note, {size.width - right - style::text_width(note, 0.5), 28}, 0.5, style::reddish_purple);
  }
  draw_legend(img, legend, left, 56, legend_w);

  auto [s0, s1] = range_of({&d.human, &d.predicted, &d.mc_mean, &d.predicted_b, &d.mc_mean_b}, 0, 0);
  double lim = std::max(std::abs(s0), std::abs(s1));
  Panel steer{{left, top, w, h1}, x0, x1, -lim, lim};
  shade_segments(img, steer, d);
  axes(img, steer, d.steering_origin.empty() ? "steering [deg]" : "steering [deg, " + d.steering_origin + "]", false);
  cv::line(img, {steer.r.x, steer.py(0)}, {steer.r.x + w, steer.py(0)}, style::gray, 1);
  band(img, steer, d.t, d.mc_mean, d.mc_var, style::vermillion);
  if (d.compared()) band(img, steer, d.t, d.mc_mean_b, d.mc_var_b, style::blue);
  series(img, steer, d.t, d.human, style::sky_blue);
  series(img, steer, d.t, d.predicted, style::vermillion);
  if (d.compared()) series(img, steer, d.t, d.predicted_b, style::blue);

  // One variance scale for both models, so that their uncertainty compares at a glance.
  auto [v0, v1] = range_of({&d.mc_var, &d.mc_var_b}, 0, 0);
  Panel var{{left, top + h1 + gap, w, h2}, x0, x1, std::min(0.0, v0), v1};
  shade_segments(img, var, d);
  axes(img, var, "MC var [deg^2]", false);
  series(img, var, d.t, d.mc_var, d.compared() ? style::vermillion : style::blue);
  if (d.compared()) series(img, var, d.t, d.mc_var_b, style::blue);
  if (all_nan(d.mc_var) && all_nan(d.mc_var_b))
    style::text(img, "n/a", {var.r.x + w / 2 - 15, var.r.y + h2 / 2 + 6}, 0.7, style::gray, 2);

  // KL (0..max) on the left axis, CC (-1..1, usually 0..1) on its own right axis: on one scale a KL
  // peak of 5 flattens the CC line.
  auto [k0, k1] = range_of({&d.kl}, 0, 0);
  auto [c0, c1] = range_of({&d.cc}, 0, 0);
  Panel kl{{left, top + h1 + h2 + 2 * gap, w, h3}, x0, x1, std::min(k0, 0.0), std::max(k1, 1.0)};
  Panel cc{kl.r, x0, x1, std::min(c0, 0.0), 1.0};
  shade_segments(img, kl, d);
  axes(img, kl, "KL", true);
  right_axis(img, cc, "CC", style::black);
  series(img, kl, d.t, d.kl, style::bluish_green);
  series(img, cc, d.t, d.cc, style::black, 1);
  if (all_nan(d.kl) && all_nan(d.cc))
    style::text(img, "n/a", {kl.r.x + w / 2 - 15, kl.r.y + h3 / 2 + 6}, 0.7, style::gray, 2);
  std::string xl = "time [s]";
  style::text(img, xl, {left + w / 2 - style::text_width(xl, 0.5) / 2, size.height - 12}, 0.5, style::black);
  return img;
}

}  // namespace gd
