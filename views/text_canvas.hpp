// A Canvas in memory, for golden-screen tests and for the latency benchmark: the screen as text.
#pragma once
#include <string>
#include <vector>

#include "views/canvas.hpp"

namespace gd::ui {

class TextCanvas : public Canvas {
 public:
  TextCanvas(int width, int height, bool unicode = true, int colors = 256);
  int width() const override { return w_; }
  int height() const override { return h_; }
  bool unicode() const override { return unicode_; }
  int colors() const override { return colors_; }
  void put(int x, int y, char32_t ch, Style style) override;

  char32_t at(int x, int y) const { return cells_[static_cast<std::size_t>(y * w_ + x)]; }
  Style style_at(int x, int y) const { return styles_[static_cast<std::size_t>(y * w_ + x)]; }
  std::string row(int y) const;  // UTF-8, trailing spaces trimmed
  std::string str() const;       // all rows joined by '\n'
  void clear();

 private:
  int w_, h_;
  bool unicode_;
  int colors_;
  std::vector<char32_t> cells_;
  std::vector<Style> styles_;
};

}  // namespace gd::ui
