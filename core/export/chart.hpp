// Charts of experiment results for reports: a line chart (a measure against a setting, one line
// per method, +-1 sd error bars over seeds) and a grouped bar chart (methods x groups, the mean as
// a bar, +-1 sd, and every seed's value as a dot, so a reader sees the spread and not only the
// mean). White background, the export palette, ASCII text.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace gd {

struct ChartSeries {
  std::string name;
  cv::Scalar colour;
  std::vector<double> x, y, err;  // err: +-1 sd (empty or NaN: no bar); NaN y: a gap
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
};

struct BarGroup {
  std::string name;  // legend entry ("seen", "unseen")
  cv::Scalar colour;
  std::vector<double> mean, err;            // per category
  std::vector<std::vector<double>> points;  // per category: each seed's value
};

struct BarChart {
  std::string title, y_label;
  std::vector<std::string> categories;  // along x
  std::vector<BarGroup> groups;         // bars side by side within a category
};

cv::Mat render_line_chart(const LineChart& chart, cv::Size size = {900, 540});
cv::Mat render_bar_chart(const BarChart& chart, cv::Size size = {900, 540});

// The plot area both charts use for `size` (inside the axes): for tests and for placing notes.
cv::Rect chart_plot_area(cv::Size size);

}  // namespace gd
