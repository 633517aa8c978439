#include "core/export/gaze_trail.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/export/export_style.hpp"

namespace gd {

namespace {

// Opacity steps: a sample's alpha is rounded to 1/64 (at most 1% off, under one gray level in
// four) so that samples on the same dot at nearly the same age share one.
constexpr int kAlphaSteps = 64;

struct Dot {
  cv::Point centre;
  int radius = 0;
  int alpha_step = 0;
  long samples = 0;  // drawn as this one dot
};

// Blending white with opacity a * coverage leaves (255 - x) * (1 - a * coverage) of a pixel's
// distance to white, whatever the order: n samples on one dot are one blend with (1 - a * c)^n.
// The dots are found by sorting (x, y, radius, alpha), in the order of their oldest sample.
std::vector<Dot> dots_of(const std::vector<GazePoint>& trail, cv::Size size, double t, double window, int scale) {
  struct Keyed {
    long long key;
    std::size_t first;
    Dot dot;
  };
  std::vector<Keyed> all;
  all.reserve(trail.size());
  for (const GazePoint& p : trail) {
    const double age = window > 0 ? std::clamp((t - p.t) / window, 0.0, 1.0) : 0.0;
    const cv::Point c(static_cast<int>(p.x * size.width), static_cast<int>(p.y * size.height));
    const int r = std::max(2, static_cast<int>(std::lround((1.0 + 1.5 * (1 - age)) * scale)));
    const int a = static_cast<int>(std::lround((0.25 + 0.6 * (1 - age)) * kAlphaSteps));
    const long long key = ((static_cast<long long>(c.x) & 0xFFFFF) << 36) |
                          ((static_cast<long long>(c.y) & 0xFFFFF) << 16) | ((static_cast<long long>(r) & 0x3FF) << 7) |
                          (a & 0x7F);
    all.push_back({key, all.size(), {c, r, a, 1}});
  }
  std::sort(all.begin(), all.end(),
            [](const Keyed& x, const Keyed& y) { return x.key != y.key ? x.key < y.key : x.first < y.first; });
  std::vector<Keyed> merged;
  for (const Keyed& k : all) {
    if (!merged.empty() && merged.back().key == k.key)
      ++merged.back().dot.samples;
    else
      merged.push_back(k);
  }
  std::sort(merged.begin(), merged.end(), [](const Keyed& x, const Keyed& y) { return x.first < y.first; });
  std::vector<Dot> dots;
  dots.reserve(merged.size());
  for (const Keyed& k : merged) dots.push_back(k.dot);
  return dots;
}

// Every stride-th sample and the newest, so that a thinned trail keeps its extent in time.
std::vector<GazePoint> thinned(const std::vector<GazePoint>& trail) {
  if (trail.size() <= max_trail_samples) return trail;
  const std::size_t stride = (trail.size() + max_trail_samples - 2) / (max_trail_samples - 1);
  std::vector<GazePoint> out;
  out.reserve(max_trail_samples);
  for (std::size_t i = 0; i + 1 < trail.size(); i += stride) out.push_back(trail[i]);
  out.push_back(trail.back());
  return out;
}

void blend_dot(cv::Mat& img, const Dot& d) {
  const cv::Rect box =
      cv::Rect(d.centre.x - d.radius - 2, d.centre.y - d.radius - 2, 2 * d.radius + 5, 2 * d.radius + 5) &
      cv::Rect(0, 0, img.cols, img.rows);
  if (box.empty()) return;
  cv::Mat coverage(box.size(), CV_8U, cv::Scalar(0));
  cv::circle(coverage, d.centre - box.tl(), d.radius, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  const double a = static_cast<double>(d.alpha_step) / kAlphaSteps;
  std::array<float, 256> keep{};  // the share of the distance to white that stays, per coverage
  for (int c = 0; c < 256; ++c) {
    const double one = 1 - a * c / 255.0;
    keep[static_cast<std::size_t>(c)] =
        static_cast<float>(d.samples == 1 ? one : std::pow(one, static_cast<double>(d.samples)));
  }
  for (int y = 0; y < box.height; ++y) {
    const uchar* cov = coverage.ptr<uchar>(y);
    cv::Vec3b* px = img.ptr<cv::Vec3b>(box.y + y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (!cov[x]) continue;
      const float k = keep[cov[x]];
      for (int ch = 0; ch < 3; ++ch) px[x][ch] = cv::saturate_cast<uchar>(255.f - (255.f - px[x][ch]) * k);
    }
  }
}

}  // namespace

void draw_gaze_trail(cv::Mat& img, const std::vector<GazePoint>& trail, double t, double window, int scale) {
  if (trail.empty() || img.type() != CV_8UC3) return;
  for (const Dot& d : dots_of(thinned(trail), img.size(), t, window, scale)) blend_dot(img, d);
  // The newest sample: a ring and a cross that read on any background.
  const cv::Point c(static_cast<int>(trail.back().x * img.cols), static_cast<int>(trail.back().y * img.rows));
  cv::circle(img, c, 4 * scale, style::black, 3, cv::LINE_AA);
  cv::circle(img, c, 4 * scale, style::white, 1, cv::LINE_AA);
  cv::line(img, {c.x - 6 * scale, c.y}, {c.x - 2 * scale, c.y}, style::white, 1, cv::LINE_AA);
  cv::line(img, {c.x + 2 * scale, c.y}, {c.x + 6 * scale, c.y}, style::white, 1, cv::LINE_AA);
}

}  // namespace gd
