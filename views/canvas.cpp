#include "views/canvas.hpp"

namespace gd::ui {

std::u32string utf8_decode(std::string_view s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + static_cast<std::size_t>(len) > s.size()) {
      out += U'\uFFFD';
      ++i;
      continue;
    }
    char32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    bool ok = true;
    for (int k = 1; k < len; ++k) {
      unsigned char cc = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cc >> 6) != 2) {
        ok = false;
        break;
      }
      cp = (cp << 6) | (cc & 0x3F);
    }
    out += ok ? cp : U'\uFFFD';
    i += ok ? static_cast<std::size_t>(len) : 1;
  }
  return out;
}

std::string utf8_encode(char32_t c) {
  std::string s;
  if (c < 0x80)
    s += static_cast<char>(c);
  else if (c < 0x800) {
    s += static_cast<char>(0xC0 | (c >> 6));
    s += static_cast<char>(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    s += static_cast<char>(0xE0 | (c >> 12));
    s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    s += static_cast<char>(0xF0 | (c >> 18));
    s += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (c & 0x3F));
  }
  return s;
}

int display_width(std::string_view utf8) { return static_cast<int>(utf8_decode(utf8).size()); }

int Canvas::text(int x, int y, std::string_view utf8, Style style, int max_width) {
  int limit = max_width < 0 ? width() - x : max_width;
  int n = 0;
  for (char32_t c : utf8_decode(utf8)) {
    if (n >= limit) break;
    if (!unicode() && c >= 0x80) c = '?';
    put(x + n, y, c, style);
    ++n;
  }
  return n;
}

void Canvas::fill(Rect r, char32_t ch, Style style) {
  for (int y = r.y; y < r.y + r.h; ++y)
    for (int x = r.x; x < r.x + r.w; ++x) put(x, y, ch, style);
}

void Canvas::box(Rect r, Style style, std::string_view title) {
  if (r.w < 2 || r.h < 2) return;
  bool u = unicode();
  char32_t h = u ? U'─' : '-', v = u ? U'│' : '|';
  char32_t tl = u ? U'┌' : '+', tr = u ? U'┐' : '+', bl = u ? U'└' : '+', br = u ? U'┘' : '+';
  for (int x = r.x + 1; x < r.x + r.w - 1; ++x) {
    put(x, r.y, h, style);
    put(x, r.y + r.h - 1, h, style);
  }
  for (int y = r.y + 1; y < r.y + r.h - 1; ++y) {
    put(r.x, y, v, style);
    put(r.x + r.w - 1, y, v, style);
  }
  put(r.x, r.y, tl, style);
  put(r.x + r.w - 1, r.y, tr, style);
  put(r.x, r.y + r.h - 1, bl, style);
  put(r.x + r.w - 1, r.y + r.h - 1, br, style);
  if (!title.empty() && r.w > 4) {
    Style t = style;
    t.bold = true;
    text(r.x + 2, r.y, std::string(" ") + std::string(title) + " ", t, r.w - 4);
  }
}

}  // namespace gd::ui
