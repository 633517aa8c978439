// The report's charts: what is drawn where, measured on the pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "core/export/chart.hpp"

using namespace gd;

namespace {

const cv::Scalar kColour{10, 200, 30};

// Pixels of `colour` in column x within the plot area (the legend's swatch is above it).
int column_height(const cv::Mat& img, int x, const cv::Scalar& colour) {
  const cv::Rect area = chart_plot_area(img.size());
  int n = 0;
  for (int y = area.y; y < area.y + area.height; ++y) {
    const auto p = img.at<cv::Vec3b>(y, x);
    n += p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2];
  }
  return n;
}

}  // namespace

TEST(Chart, BarsAreProportionalToTheirValuesFromZero) {
  BarChart c{"t", "y", {"a", "b"}, {BarGroup{"g", kColour, {1.0, 2.0}, {NAN, NAN}, {}}}};
  const cv::Mat img = render_bar_chart(c, {600, 400});
  const cv::Rect area = chart_plot_area({600, 400});
  // The middle of each category's single bar.
  const int xa = area.x + area.width / 4, xb = area.x + 3 * area.width / 4;
  const int ha = column_height(img, xa, kColour), hb = column_height(img, xb, kColour);
  ASSERT_GT(ha, 10);
  EXPECT_NEAR(static_cast<double>(hb) / ha, 2.0, 0.03);
}

TEST(Chart, LineChartDrawsFiniteSeriesOnlyAndSkipsGaps) {
  LineChart c{"t", "x", "y", {ChartSeries{"s", kColour, {0, 1, 2}, {1, NAN, 3}, {}}}};
  const cv::Mat img = render_line_chart(c, {600, 400});
  const cv::Rect area = chart_plot_area({600, 400});
  long inside = 0;
  for (int x = area.x + 1; x < area.x + area.width - 1; ++x) inside += column_height(img, x, kColour);
  // Two marker dots, no line across the gap: a few dozen pixels, not a line's hundreds.
  EXPECT_GT(inside, 20);
  EXPECT_LT(inside, 160);
  LineChart joined{"t", "x", "y", {ChartSeries{"s", kColour, {0, 1, 2}, {1, 2, 3}, {}}}};
  const cv::Mat line = render_line_chart(joined, {600, 400});
  long line_px = 0;
  for (int x = area.x + 1; x < area.x + area.width - 1; ++x) line_px += column_height(line, x, kColour);
  EXPECT_GT(line_px, 2 * inside);
}
