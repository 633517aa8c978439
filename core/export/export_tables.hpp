// CSV exports: the per-frame table (frame,t,steering,predicted,mc_mean,mc_var,kl,cc,segment; an
// empty cell = not available) and the segments as Pupil-style annotations
// (index,timestamp,label,duration: first frame, its time in s, the kind, the length in s).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "core/labels/segments.hpp"

namespace gd {

struct FrameTableRow {
  long frame = 0;
  double t = 0, steering = 0;
  double predicted = NAN, mc_mean = NAN, mc_var = NAN, kl = NAN, cc = NAN;
};

std::string frames_table_csv(const std::vector<FrameTableRow>& rows, const Segments& segments);
// `t` holds every frame's time of the drive; `fps` gives the last frame's duration.
std::string annotations_csv(const Segments& segments, const std::vector<double>& t, double fps);

}  // namespace gd
