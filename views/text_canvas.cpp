#include "views/text_canvas.hpp"

namespace gd::ui {

TextCanvas::TextCanvas(int width, int height, bool unicode, int colors)
    : w_(width), h_(height), unicode_(unicode), colors_(colors) {
  clear();
}

void TextCanvas::clear() {
  cells_.assign(static_cast<std::size_t>(w_ * h_), U' ');
  styles_.assign(static_cast<std::size_t>(w_ * h_), Style{});
}

void TextCanvas::put(int x, int y, char32_t ch, Style style) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  cells_[static_cast<std::size_t>(y * w_ + x)] = ch;
  styles_[static_cast<std::size_t>(y * w_ + x)] = style;
}

std::string TextCanvas::row(int y) const {
  std::string s;
  int last = w_ - 1;
  while (last >= 0 && at(last, y) == U' ') --last;
  for (int x = 0; x <= last; ++x) s += utf8_encode(at(x, y));
  return s;
}

std::string TextCanvas::str() const {
  std::string s;
  for (int y = 0; y < h_; ++y) s += row(y) + (y + 1 < h_ ? "\n" : "");
  return s;
}

}  // namespace gd::ui
