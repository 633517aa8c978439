#include "core/export/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/export/export_style.hpp"
#include "core/export/gaze_trail.hpp"
#include "core/export/timeline_plot.hpp"

namespace gd {

namespace {

constexpr int kHeader = 78, kStrip = 74, kLegend = 34;

cv::Mat unit_map(const cv::Mat& m, cv::Size size) {
  cv::Mat out;
  cv::resize(m, out, size, 0, 0, cv::INTER_LINEAR);
  out.convertTo(out, CV_32F);
  double mx = 0;
  cv::minMaxLoc(out, nullptr, &mx);
  if (mx > 0) out *= 1.0 / mx;
  return out;
}

// Heat map: inferno colours (perceptually uniform, colour-blind safe) with alpha rising with the map.
void draw_heat(cv::Mat& img, const cv::Mat& map) {
  cv::Mat w = unit_map(map, img.size());
  cv::Mat w8, colours;
  w.convertTo(w8, CV_8U, 255.0 * 0.65, 255.0 * 0.35);  // skip inferno's dark end, which would shade the road
  cv::applyColorMap(w8, colours, cv::COLORMAP_INFERNO);
  for (int y = 0; y < img.rows; ++y) {
    const float* wr = w.ptr<float>(y);
    const cv::Vec3b* cr = colours.ptr<cv::Vec3b>(y);
    cv::Vec3b* ir = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      float a = wr[x] < 0.03f ? 0.f : 0.65f * wr[x];
      for (int c = 0; c < 3; ++c) ir[x][c] = cv::saturate_cast<uchar>(ir[x][c] * (1 - a) + cr[x][c] * a);
    }
  }
}

void draw_contours(cv::Mat& img, const cv::Mat& map, int scale) {
  cv::Mat w = unit_map(map, img.size());
  for (double level : {0.25, 0.5, 0.75}) {
    cv::Mat mask = w >= level;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, style::black, std::max(3, scale + 1), cv::LINE_AA);
    cv::drawContours(img, contours, -1, style::bluish_green, std::max(1, scale - 1), cv::LINE_AA);
  }
}

void triangle(cv::Mat& img, cv::Point tip, int size, bool pointing_down, const cv::Scalar& colour) {
  int dy = pointing_down ? -size : size;
  std::vector<cv::Point> pts = {tip, {tip.x - size / 2 - 2, tip.y + dy}, {tip.x + size / 2 + 2, tip.y + dy}};
  cv::fillConvexPoly(img, pts, colour, cv::LINE_AA);
  cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, style::black, 1, cv::LINE_AA);
}

double abs_or_0(double v) { return std::isnan(v) ? 0.0 : std::abs(v); }

void draw_strip(cv::Mat& out, cv::Rect r, const OverlayData& d) {
  const bool compared = !d.model_b.empty();
  double range =
      d.steering_range > 0
          ? d.steering_range
          : steering_strip_range(std::max({abs_or_0(d.human), abs_or_0(d.predicted), abs_or_0(d.predicted_b)}));
  cv::rectangle(out, r, style::panel, cv::FILLED);
  const int x0 = r.x + 70, x1 = r.x + r.width - 70, y = r.y + r.height / 2;
  auto xs = [&](double deg) {
    return x0 + static_cast<int>(std::lround((std::clamp(deg, -range, range) + range) / (2 * range) * (x1 - x0)));
  };
  cv::line(out, {x0, y}, {x1, y}, style::light_gray, 1, cv::LINE_AA);
  auto ticks = nice_ticks(-range, range, 10);
  double step = ticks.size() > 1 ? ticks[1] - ticks[0] : range;
  for (double deg : ticks) {
    int x = xs(deg);
    cv::line(out, {x, y - (deg == 0 ? 8 : 4)}, {x, y + (deg == 0 ? 8 : 4)}, style::light_gray, 1, cv::LINE_AA);
    std::string s = style::value(deg, step >= 1 ? 0 : step >= 0.1 ? 1 : 2);
    style::text(out, s, {x - style::text_width(s, 0.38) / 2, y + 22}, 0.38, style::gray);
  }
  style::text(out, "left", {r.x + 8, y + 5}, 0.45, style::gray);
  style::text(out, "right", {r.x + r.width - 52, y + 5}, 0.45, style::gray);
  style::text(out, d.steering_origin.empty() ? "steering [deg]" : "steering [deg, " + d.steering_origin + "]",
              {r.x + 8, r.y + 16}, 0.42, style::light_gray);
  // MC bands below the axis: A's, and B's under it when compared.
  auto mc_band = [&](double mean, double var, int top, int height, const cv::Scalar& colour) {
    if (std::isnan(mean) || std::isnan(var)) return;
    double sd = std::sqrt(std::max(0.0, var));
    int a = xs(mean - sd), b = xs(mean + sd);
    style::blend_rect(out, {a, top, std::max(2, b - a), height}, colour, 0.45);
    cv::line(out, {xs(mean), top}, {xs(mean), top + height}, colour, 1, cv::LINE_AA);
  };
  mc_band(d.mc_mean, d.mc_var, y + 2, compared ? 7 : 14, style::vermillion);
  if (compared) mc_band(d.mc_mean_b, d.mc_var_b, y + 9, 7, style::blue);
  if (!std::isnan(d.human)) triangle(out, {xs(d.human), y - 2}, 12, true, style::sky_blue);
  if (!std::isnan(d.predicted)) triangle(out, {xs(d.predicted), y + 2}, 12, false, style::vermillion);
  // B's marker is smaller and drawn last, so that both stay visible where the models agree.
  if (compared && !std::isnan(d.predicted_b)) triangle(out, {xs(d.predicted_b), y + 2}, 8, false, style::blue);
  auto sigma = [](double var) {
    return std::isnan(var) ? std::string() : " +-" + style::value(std::sqrt(std::max(0.0, var)), 2);
  };
  std::string right =
      compared
          ? "human " + style::value(d.human, 2, true) + "   A " + style::value(d.predicted, 2, true) + sigma(d.mc_var) +
                "   B " + style::value(d.predicted_b, 2, true) + sigma(d.mc_var_b)
          : "human " + style::value(d.human, 2, true) + "   predicted " + style::value(d.predicted, 2, true) +
                (std::isnan(d.mc_var) ? "" : "   MC +-1 sigma " + style::value(std::sqrt(std::max(0.0, d.mc_var)), 2));
  style::text(out, right, {r.x + r.width - style::text_width(right, 0.42) - 8, r.y + 16}, 0.42, style::light_gray);
}

void draw_header(cv::Mat& out, int width, const OverlayData& d) {
  cv::rectangle(out, {0, 0, width, kHeader}, style::panel, cv::FILLED);
  const bool compared = !d.model_b.empty();
  std::string l1 = d.drive + "   frame " + std::to_string(d.frame) + "   t " + style::value(d.t, 2) + " s" +
                   (compared ? "   A " + (d.model.empty() ? "n/a" : d.model) + "  B " + d.model_b
                             : "   model " + (d.model.empty() ? "n/a" : d.model));
  style::text(out, l1, {10, 22}, 0.6, style::white, 1);
  std::string gaze = "gaze vs real:  estimated KL " + style::value(d.kl, 2) + " CC " + style::value(d.cc, 2) +
                     "   blob KL " + style::value(d.kl_blob, 2) + " CC " + style::value(d.cc_blob, 2);
  style::text(out, gaze, {10, 69}, 0.48, style::light_gray, 1);
  std::string net = d.network.empty() ? "" : " (" + d.network + " net)";
  std::string mc = std::isnan(d.mc_var) ? "MC var n/a"
                                        : "MC mean " + style::value(d.mc_mean, 2, true) + " var " +
                                              style::value(d.mc_var, 4) + " deg^2 (T=" + std::to_string(d.mc_T) + ")";
  std::string l2 = "human " + style::value(d.human, 2, true) + " deg   predicted " +
                   style::value(d.predicted, 2, true) + " deg" + net + "   " + mc;
  if (compared)
    l2 = "human " + style::value(d.human, 2, true) + " deg   A " + style::value(d.predicted, 2, true) + net + "  B " +
         style::value(d.predicted_b, 2, true) + "  A-B " + style::value(d.predicted - d.predicted_b, 2, true) +
         " deg   MC var A " + style::value(d.mc_var, 4) + " B " + style::value(d.mc_var_b, 4) + " deg^2";
  style::text(out, l2, {10, 47}, 0.48, style::light_gray, 1);
}

void draw_legend(cv::Mat& out, cv::Rect r, const OverlayData& d) {
  cv::rectangle(out, r, style::panel, cv::FILLED);
  int x = r.x + 10, y = r.y + r.height / 2 + 5;
  cv::Mat grad(1, 40, CV_8U);
  for (int i = 0; i < 40; ++i) grad.at<uchar>(0, i) = static_cast<uchar>(90 + i * 165 / 39);
  cv::Mat gc;
  cv::applyColorMap(grad, gc, cv::COLORMAP_INFERNO);
  cv::resize(gc, gc, {40, 12}, 0, 0, cv::INTER_NEAREST);
  gc.copyTo(out(cv::Rect(x, y - 10, 40, 12)));
  x += 46;
  x += style::text(out,
                   d.real_gaze.empty() ? "real gaze: n/a"
                   : d.synthetic_gaze  ? "real gaze (synthetic pairing)"
                                       : "real gaze",
                   {x, y}, 0.45, style::light_gray) +
       22;
  cv::circle(out, {x + 8, y - 4}, 7, style::bluish_green, 2, cv::LINE_AA);
  x += 22;
  x += style::text(out, d.estimated_gaze.empty() ? "estimated gaze: n/a" : "estimated gaze", {x, y}, 0.45,
                   style::light_gray) +
       22;
  cv::circle(out, {x + 5, y - 4}, 5, style::white, cv::FILLED, cv::LINE_AA);
  x += 16;
  x += style::text(out, "gaze trail " + style::value(d.window_s, 1) + " s", {x, y}, 0.45, style::light_gray) + 22;
  triangle(out, {x + 6, y + 1}, 10, true, style::sky_blue);
  x += 18;
  x += style::text(out, "human", {x, y}, 0.45, style::light_gray) + 18;
  triangle(out, {x + 6, y - 9}, 10, false, style::vermillion);
  x += 18;
  if (d.model_b.empty()) {
    style::text(out, "predicted, MC +-1 sigma", {x, y}, 0.45, style::light_gray);
    return;
  }
  x +=
      style::text(out, "A " + (d.model.empty() ? std::string("model") : d.model), {x, y}, 0.45, style::light_gray) + 18;
  triangle(out, {x + 4, y - 7}, 8, false, style::blue);
  x += 14;
  style::text(out, "B " + d.model_b + " (bands: MC +-1 sigma)", {x, y}, 0.45, style::light_gray);
}

}  // namespace

double steering_strip_range(double max_abs) {
  double want = std::max(0.25, 1.25 * max_abs);
  for (double m : {0.25, 0.5, 1.0, 2.0, 2.5, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 45.0})
    if (want <= m) return m;
  return std::ceil(want / 10) * 10;
}

cv::Mat render_overlay(const OverlayData& d, const OverlayOptions& o) {
  const int scale = std::max(1, o.scale);
  const int iw = d.image.empty() ? 320 * scale : d.image.cols * scale,
            ih = d.image.empty() ? 160 * scale : d.image.rows * scale;
  const int width = std::max(iw, 900);
  cv::Mat out(kHeader + ih + kStrip + kLegend, width, CV_8UC3, style::panel);
  draw_header(out, width, d);
  cv::Rect img_rect((width - iw) / 2, kHeader, iw, ih);
  cv::Mat img;
  if (d.image.empty()) {
    img = cv::Mat(ih, iw, CV_8UC3, cv::Scalar(60, 60, 60));
    style::text(img, "no image", {iw / 2 - 60, ih / 2}, 1.0, style::light_gray, 2);
  } else {
    cv::Mat bgr = d.image;
    if (bgr.channels() == 1) cv::cvtColor(d.image, bgr, cv::COLOR_GRAY2BGR);
    cv::resize(bgr, img, {iw, ih}, 0, 0, cv::INTER_LINEAR);
  }
  if (!d.real_gaze.empty()) draw_heat(img, d.real_gaze);
  if (!d.estimated_gaze.empty()) draw_contours(img, d.estimated_gaze, scale);
  draw_gaze_trail(img, d.trail, d.t, d.window_s, scale);
  if (d.overtake || d.exclude) {
    std::string badge =
        d.overtake ? "OVERTAKE" + (d.network.empty() ? std::string() : " - " + d.network + " net") : "EXCLUDED";
    style::label(img, badge, {iw - style::text_width(badge, 0.7, 2) - 14, 30}, 0.7, style::black,
                 d.overtake ? style::orange : style::reddish_purple, 2, 6);
  }
  if (d.real_gaze.empty()) style::label(img, "real gaze: n/a", {10, ih - 12}, 0.5, style::white, style::panel);
  img.copyTo(out(img_rect));
  draw_strip(out, {0, kHeader + ih, width, kStrip}, d);
  draw_legend(out, {0, kHeader + ih + kStrip, width, kLegend}, d);
  return out;
}

}  // namespace gd
