#include "views/ncurses_canvas.hpp"

#include <curses.h>

namespace gd::ui {

NcursesCanvas::NcursesCanvas(bool unicode, int colors) : unicode_(unicode), colors_(colors) {}

int NcursesCanvas::width() const { return COLS; }
int NcursesCanvas::height() const { return LINES; }

static int reduce(int colour, int colors) {
  if (colour < 0 || colors >= 256) return colour;
  if (colors < 8) return -1;
  // 16 basic colours only: keep 0..15, map the rest to white/black by brightness.
  if (colour < 16) return colour % colors;
  if (colour >= 232) return colour >= 244 ? 7 : 0;
  return 7;
}

int NcursesCanvas::pair_for(const Style& s) {
  if (colors_ <= 0) return 0;
  int fg = reduce(s.fg, colors_), bg = reduce(s.bg, colors_);
  if (fg < 0 && bg < 0) return 0;
  int pair = alloc_pair(fg, bg);  // extended pairs; reuses least-recently-used ones when full
  return pair < 0 ? 0 : pair;
}

void NcursesCanvas::put(int x, int y, char32_t ch, Style style) {
  if (x < 0 || y < 0 || x >= COLS || y >= LINES) return;
  attr_t attrs = A_NORMAL;
  if (style.bold) attrs |= A_BOLD;
  if (style.reverse) attrs |= A_REVERSE;
  if (style.dim) attrs |= A_DIM;
  if (style.underline) attrs |= A_UNDERLINE;
  int pair = pair_for(style);
  wchar_t wch[2] = {static_cast<wchar_t>(unicode_ || ch < 0x80 ? ch : '?'), 0};
  cchar_t cc;
  setcchar(&cc, wch, attrs, 0, &pair);  // the opts pointer carries the extended pair number
  // The bottom-right cell scrolls in some terminals with add_wch; mvadd_wch there is harmless
  // because scrollok is off.
  mvadd_wch(y, x, &cc);
}

}  // namespace gd::ui
