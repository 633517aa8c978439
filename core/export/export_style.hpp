// The look shared by every exported image: one colour-blind-safe palette (Okabe & Ito, as BGR),
// Hershey text in ASCII with a backing box for legibility, and small drawing helpers.
#pragma once
#include <cmath>
#include <opencv2/core.hpp>
#include <string>

namespace gd::style {

// Okabe-Ito, BGR.
inline const cv::Scalar orange{0, 159, 230};        // overtake
inline const cv::Scalar sky_blue{233, 180, 86};     // human steering
inline const cv::Scalar bluish_green{115, 158, 0};  // estimated gaze, KL
inline const cv::Scalar yellow{66, 228, 240};
inline const cv::Scalar blue{178, 114, 0};              // MC variance
inline const cv::Scalar vermillion{0, 94, 213};         // predicted steering
inline const cv::Scalar reddish_purple{167, 121, 204};  // exclude
inline const cv::Scalar black{0, 0, 0}, white{255, 255, 255}, gray{128, 128, 128}, light_gray{215, 215, 215};
inline const cv::Scalar panel{32, 32, 32};

constexpr int font = 0;  // cv::FONT_HERSHEY_SIMPLEX

// Text at baseline-left `org`; returns its width in pixels.
int text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& colour, int thickness = 1);
int text_width(const std::string& s, double scale, int thickness = 1);
// Text on a filled box (for labels over images).
void label(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& fg, const cv::Scalar& bg,
           int thickness = 1, int pad = 4);
// Fills a rectangle blended with `alpha`.
void blend_rect(cv::Mat& img, cv::Rect r, const cv::Scalar& colour, double alpha);
// "n/a" for NaN, else fixed decimals with an optional sign.
std::string value(double v, int decimals, bool sign = false);

// A plot's data area: data (x, y) in [x0, x1] x [y0, y1] to pixels of `r` (y up).
struct PlotArea {
  cv::Rect r;
  double x0, x1, y0, y1;
  int px(double x) const { return r.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * r.width)); }
  int py(double y) const { return r.y + r.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * r.height)); }
};
// An axis tick's label at a tick spacing of `step`: as many decimals as the spacing needs (0 to 5).
std::string tick_label(double v, double step);

}  // namespace gd::style
