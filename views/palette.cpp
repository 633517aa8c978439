#include "views/palette.hpp"

#include <algorithm>
#include <cmath>

namespace gd::ui::palette {

static const int kCube[6] = {0, 95, 135, 175, 215, 255};

static int cube_index(int v) {
  int best = 0;
  for (int i = 1; i < 6; ++i)
    if (std::abs(kCube[i] - v) < std::abs(kCube[best] - v)) best = i;
  return best;
}

std::int16_t xterm_from_rgb(int r, int g, int b) {
  int ri = cube_index(r), gi = cube_index(g), bi = cube_index(b);
  int cr = kCube[ri], cg = kCube[gi], cb = kCube[bi];
  int cube_err = (cr - r) * (cr - r) + (cg - g) * (cg - g) + (cb - b) * (cb - b);
  int gray = (r + g + b) / 3;
  int gi2 = std::clamp((gray - 8 + 5) / 10, 0, 23);
  int gv = 8 + 10 * gi2;
  int gray_err = (gv - r) * (gv - r) + (gv - g) * (gv - g) + (gv - b) * (gv - b);
  if (gray_err < cube_err) return static_cast<std::int16_t>(232 + gi2);
  return static_cast<std::int16_t>(16 + 36 * ri + 6 * gi + bi);
}

std::int16_t xterm_gray(int level) {
  level = std::clamp(level, 0, 255);
  if (level < 4) return 16;
  if (level > 246) return 231;
  return static_cast<std::int16_t>(232 + std::clamp((level - 8 + 5) / 10, 0, 23));
}

std::int16_t heat_tint(int gray, float w) {
  w = std::clamp(w, 0.f, 1.f);
  if (w < 0.05f) return xterm_gray(gray);
  // Blend towards a warm yellow-orange: legible over any gray and distinct for colour-blind viewers.
  float r = gray + w * (250 - gray), g = gray + w * (200 - gray), b = gray * (1 - w) + w * 20;
  return xterm_from_rgb(static_cast<int>(r), static_cast<int>(g), static_cast<int>(b));
}

}  // namespace gd::ui::palette
