// The drawing surface of every view: cells of one Unicode character with a 256-colour style. Views
// draw on a Canvas and never call ncurses; the ncurses and text implementations are interchangeable.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace gd::ui {

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
  bool empty() const { return w <= 0 || h <= 0; }
  bool contains(int px, int py) const { return px >= x && px < x + w && py >= y && py < y + h; }
};

struct Style {
  std::int16_t fg = -1, bg = -1;  // xterm-256 palette index; -1 = the terminal's default
  bool bold = false, reverse = false, dim = false, underline = false;
  bool operator==(const Style&) const = default;
};

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual bool unicode() const = 0;  // UTF-8 output possible (else ASCII fallbacks)
  virtual int colors() const = 0;    // 256, 8 or 0
  // One cell; out-of-bounds writes are ignored (views may overflow their rectangle's edge).
  virtual void put(int x, int y, char32_t ch, Style style) = 0;

  // UTF-8 text from (x, y), cut at max_width cells (<0: to the canvas edge); returns cells written.
  int text(int x, int y, std::string_view utf8, Style style = {}, int max_width = -1);
  void fill(Rect r, char32_t ch, Style style = {});
  void box(Rect r, Style style = {}, std::string_view title = {});
};

// Decodes UTF-8 into code points; invalid bytes become U+FFFD.
std::u32string utf8_decode(std::string_view s);
std::string utf8_encode(char32_t c);
int display_width(std::string_view utf8);  // cells (all our glyphs are one cell wide)

}  // namespace gd::ui
