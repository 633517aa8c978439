// One colour-blind-safe palette (Okabe & Ito) for every view, as xterm-256 indices, and the
// mapping of gray levels and heat tints onto the 256-colour cube.
#pragma once
#include <cstdint>

namespace gd::ui::palette {

// Okabe-Ito colours, nearest xterm-256 entries.
constexpr std::int16_t orange = 214;          // #E69F00: overtake segments
constexpr std::int16_t sky_blue = 74;         // #56B4E9: human steering
constexpr std::int16_t bluish_green = 36;     // #009E73: estimated gaze
constexpr std::int16_t yellow = 227;          // #F0E442: real gaze heat, highlights
constexpr std::int16_t blue = 25;             // #0072B2: MC variance
constexpr std::int16_t vermillion = 166;      // #D55E00: predicted steering, errors
constexpr std::int16_t reddish_purple = 175;  // #CC79A7: exclude segments
constexpr std::int16_t white = 255, light_gray = 250, mid_gray = 244, dark_gray = 238, black = 16;
constexpr std::int16_t panel_bg = 235;

// The nearest xterm-256 colour of an sRGB triple (cube 16..231 or gray ramp 232..255).
std::int16_t xterm_from_rgb(int r, int g, int b);
// Gray level 0..255 -> xterm-256 (black, the 24-step ramp, white).
std::int16_t xterm_gray(int level);
// A gray pixel tinted towards the heat colour by weight w in [0,1] (gaze heat map).
std::int16_t heat_tint(int gray, float w);

}  // namespace gd::ui::palette
