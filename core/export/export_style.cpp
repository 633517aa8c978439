#include "core/export/export_style.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/util/format.hpp"

namespace gd::style {

int text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& colour, int thickness) {
  cv::putText(img, s, org, font, scale, colour, thickness, cv::LINE_AA);
  return text_width(s, scale, thickness);
}

int text_width(const std::string& s, double scale, int thickness) {
  int base = 0;
  return cv::getTextSize(s, font, scale, thickness, &base).width;
}

void label(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& fg, const cv::Scalar& bg,
           int thickness, int pad) {
  int base = 0;
  cv::Size sz = cv::getTextSize(s, font, scale, thickness, &base);
  cv::rectangle(img, {org.x - pad, org.y - sz.height - pad}, {org.x + sz.width + pad, org.y + base + pad / 2}, bg,
                cv::FILLED);
  cv::putText(img, s, org, font, scale, fg, thickness, cv::LINE_AA);
}

void blend_rect(cv::Mat& img, cv::Rect r, const cv::Scalar& colour, double alpha) {
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat roi = img(r);
  cv::Mat fill(roi.size(), roi.type(), colour);
  cv::addWeighted(fill, alpha, roi, 1 - alpha, 0, roi);
}

std::string value(double v, int decimals, bool sign) {
  if (std::isnan(v)) return "n/a";
  return (sign && v >= 0 ? "+" : "") + fixed(v, decimals);
}

std::string tick_label(double v, double step) {
  const double a = std::fabs(step);
  const int decimals = a >= 1 ? 0 : a >= 0.1 ? 1 : a >= 0.01 ? 2 : a >= 0.001 ? 3 : a >= 1e-4 ? 4 : 5;
  return fixed(v, decimals);
}

}  // namespace gd::style
