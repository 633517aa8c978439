#include "core/export/chart.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/export/export_style.hpp"
#include "core/export/timeline_plot.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace {

using Axes = style::PlotArea;
using style::tick_label;

// The y range over every finite value and its error bar, padded, with 0 included when the data
// stay within 30% of it (so that bars and small differences are not exaggerated).
void y_range(const std::vector<std::pair<double, double>>& values, double& lo, double& hi) {
  lo = INFINITY;
  hi = -INFINITY;
  for (auto [v, e] : values) {
    if (!std::isfinite(v)) continue;
    const double err = std::isfinite(e) ? std::fabs(e) : 0;
    lo = std::min(lo, v - err);
    hi = std::max(hi, v + err);
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (lo > 0 && lo < 0.3 * hi) lo = 0;
  if (hi < 0 && hi > 0.3 * lo) hi = 0;
  if (!(hi > lo)) {
    const double pad = lo == 0 ? 1 : std::fabs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  const double pad = 0.06 * (hi - lo);
  if (lo != 0) lo -= pad;
  hi += pad;
}

void frame_and_y_axis(cv::Mat& img, const Axes& a, const std::string& title, const std::string& y_label) {
  style::text(img, title, {a.r.x, 26}, 0.62, style::black, 1);
  const auto ticks = nice_ticks(a.y0, a.y1, 6);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
  for (double v : ticks) {
    const int y = a.py(v);
    if (y < a.r.y || y > a.r.y + a.r.height) continue;
    cv::line(img, {a.r.x, y}, {a.r.x + a.r.width, y}, style::light_gray, 1);
    const std::string s = tick_label(v, step);
    style::text(img, s, {a.r.x - 8 - style::text_width(s, 0.42), y + 5}, 0.42, style::black);
  }
  cv::rectangle(img, a.r, style::gray, 1);
  // The y label, rotated, left of the tick labels.
  const int w = style::text_width(y_label, 0.48) + 8;
  cv::Mat lab(22, w, CV_8UC3, style::white);
  style::text(lab, y_label, {4, 16}, 0.48, style::black);
  cv::Mat rot;
  cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int y = a.r.y + std::max(0, (a.r.height - rot.rows) / 2);
  if (y + rot.rows <= img.rows && rot.cols <= img.cols) rot.copyTo(img(cv::Rect(4, y, rot.cols, rot.rows)));
}

// The legend on its own row between the title and the plot, left-aligned with the plot.
void legend(cv::Mat& img, const Axes& a, const std::vector<std::pair<std::string, cv::Scalar>>& entries) {
  int x = a.r.x;
  const int y = 50;
  for (const auto& [name, colour] : entries) {
    cv::rectangle(img, cv::Rect(x, y - 10, 16, 10), colour, cv::FILLED);
    x += 22 + style::text(img, name, {x + 22, y}, 0.45, style::black) + 18;
  }
}

void error_bar(cv::Mat& img, int x, int y_lo, int y_hi, const cv::Scalar& colour) {
  cv::line(img, {x, y_lo}, {x, y_hi}, colour, 1, cv::LINE_AA);
  cv::line(img, {x - 5, y_lo}, {x + 5, y_lo}, colour, 1, cv::LINE_AA);
  cv::line(img, {x - 5, y_hi}, {x + 5, y_hi}, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Rect chart_plot_area(cv::Size size) { return {90, 66, size.width - 90 - 30, size.height - 66 - 64}; }

cv::Mat render_line_chart(const LineChart& chart, cv::Size size) {
  cv::Mat img(size, CV_8UC3, style::white);
  std::vector<std::pair<double, double>> ys;
  double x0 = INFINITY, x1 = -INFINITY;
  for (const auto& s : chart.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      ys.emplace_back(s.y[i], i < s.err.size() ? s.err[i] : NAN);
      if (std::isfinite(s.x[i])) x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  const double xpad = 0.05 * (x1 - x0);
  Axes a{chart_plot_area(size), x0 - xpad, x1 + xpad, 0, 1};
  y_range(ys, a.y0, a.y1);
  frame_and_y_axis(img, a, chart.title, chart.y_label);
  const auto xt = nice_ticks(x0, x1, 8);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  for (double v : xt) {
    const int x = a.px(v);
    cv::line(img, {x, a.r.y + a.r.height}, {x, a.r.y + a.r.height + 5}, style::gray, 1);
    const std::string s = tick_label(v, xstep);
    style::text(img, s, {x - style::text_width(s, 0.42) / 2, a.r.y + a.r.height + 22}, 0.42, style::black);
  }
  style::text(img, chart.x_label, {a.r.x + (a.r.width - style::text_width(chart.x_label, 0.48)) / 2, size.height - 18},
              0.48, style::black);
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (const auto& s : chart.series) {
    entries.emplace_back(s.name, s.colour);
    cv::Point last{-1, -1};
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
        last = {-1, -1};
        continue;
      }
      const cv::Point p{a.px(s.x[i]), a.py(s.y[i])};
      if (i < s.err.size() && std::isfinite(s.err[i]))
        error_bar(img, p.x, a.py(s.y[i] - s.err[i]), a.py(s.y[i] + s.err[i]), s.colour);
      if (last.x >= 0) cv::line(img, last, p, s.colour, 2, cv::LINE_AA);
      cv::circle(img, p, 4, s.colour, cv::FILLED, cv::LINE_AA);
      last = p;
    }
  }
  legend(img, a, entries);
  return img;
}

cv::Mat render_bar_chart(const BarChart& chart, cv::Size size) {
  cv::Mat img(size, CV_8UC3, style::white);
  std::vector<std::pair<double, double>> ys;
  for (const auto& g : chart.groups) {
    for (std::size_t c = 0; c < g.mean.size(); ++c) ys.emplace_back(g.mean[c], c < g.err.size() ? g.err[c] : NAN);
    for (const auto& pts : g.points)
      for (double v : pts) ys.emplace_back(v, NAN);
  }
  const int n_cat = std::max<int>(1, static_cast<int>(chart.categories.size()));
  Axes a{chart_plot_area(size), 0, static_cast<double>(n_cat), 0, 1};
  y_range(ys, a.y0, a.y1);
  if (a.y0 > 0) a.y0 = 0;  // bars start at zero
  frame_and_y_axis(img, a, chart.title, chart.y_label);
  const int groups = std::max<int>(1, static_cast<int>(chart.groups.size()));
  const double slot = 1.0 / (groups + 1);  // of a category's width; half a slot of space each side
  for (int c = 0; c < n_cat; ++c) {
    if (c < static_cast<int>(chart.categories.size())) {
      const std::string& s = chart.categories[static_cast<std::size_t>(c)];
      const int x = a.px(c + 0.5);
      style::text(img, s, {x - style::text_width(s, 0.45) / 2, a.r.y + a.r.height + 22}, 0.45, style::black);
    }
    for (int g = 0; g < static_cast<int>(chart.groups.size()); ++g) {
      const BarGroup& grp = chart.groups[static_cast<std::size_t>(g)];
      const auto ci = static_cast<std::size_t>(c);
      const double left = c + slot * (0.5 + g), right = left + slot * 0.9;
      const int xl = a.px(left), xr = a.px(right), xm = (xl + xr) / 2;
      if (ci < grp.mean.size() && std::isfinite(grp.mean[ci])) {
        const int y0 = a.py(0), y = a.py(grp.mean[ci]);
        cv::rectangle(img, cv::Rect(cv::Point(xl, std::min(y, y0)), cv::Point(xr, std::max(y, y0))), grp.colour,
                      cv::FILLED);
        if (ci < grp.err.size() && std::isfinite(grp.err[ci]))
          error_bar(img, xm, a.py(grp.mean[ci] - grp.err[ci]), a.py(grp.mean[ci] + grp.err[ci]), style::black);
      }
      if (ci < grp.points.size())
        for (double v : grp.points[ci])
          if (std::isfinite(v)) {
            cv::circle(img, {xm, a.py(v)}, 4, style::white, cv::FILLED, cv::LINE_AA);
            cv::circle(img, {xm, a.py(v)}, 4, style::black, 1, cv::LINE_AA);
          }
    }
  }
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (const auto& g : chart.groups) entries.emplace_back(g.name, g.colour);
  legend(img, a, entries);
  return img;
}

}  // namespace gd
