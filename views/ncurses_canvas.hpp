// The Canvas on a real terminal through ncursesw: wide characters, 256 colours through extended
// colour pairs allocated on demand (alloc_pair), attributes. The only ncurses user besides the
// app's event loop.
#pragma once
#include "views/canvas.hpp"

namespace gd::ui {

class NcursesCanvas : public Canvas {
 public:
  // Call after the terminal is set up (newterm/initscr, start_color).
  NcursesCanvas(bool unicode, int colors);
  int width() const override;
  int height() const override;
  bool unicode() const override { return unicode_; }
  int colors() const override { return colors_; }
  void put(int x, int y, char32_t ch, Style style) override;

 private:
  int pair_for(const Style& s);
  bool unicode_;
  int colors_;
};

}  // namespace gd::ui
