// A gaze network small enough for tests to train in a second: 64 x 32, a few channels per level.
#pragma once
#include "core/nn/gaze_net.hpp"

namespace gd::test {

inline nn::GazeNetConfig tiny_gaze_config() {
  nn::GazeNetConfig c;
  c.width = 64;
  c.height = 32;
  c.widths = {4, 6, 8, 8, 8};
  c.disc_widths = {4, 6, 8};
  return c;
}

}  // namespace gd::test
