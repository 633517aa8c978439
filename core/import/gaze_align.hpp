// `gazedrop align`: the offset between a gaze file's clock and a drive's when they share none.
// Drivers look into a bend before they steer into it (the tangent point, Land and Lee 1994), so the
// horizontal gaze, shifted by a lead, correlates with the steering; the offset that maximises that
// correlation is the clocks' offset (docs/importers.md, "Aligning clocks").
#pragma once
#include <vector>

#include "core/drive/drive.hpp"
#include "core/import/gaze_import.hpp"

namespace gd {

struct AlignOptions {
  double lead_s = 1.0;       // how long the gaze leads the steering
  double max_offset_s = 60;  // offsets searched: [-max, +max]
  double step_s = 0.05;      // their spacing
  double grid_hz = 20;       // the steering is sampled at this rate over the drive
};

struct AlignResult {
  // drive t = (gaze t - first gaze t) + offset_s - as `import gaze --offset` takes it.
  double offset_s = 0;
  double correlation = 0;  // Pearson r of the steering and the lead-shifted horizontal gaze there
  double lobe_s = 0;       // the width of the peak: the offsets around it within 0.1 of its r
  double runner_up = -1;   // the best other peak (a local maximum outside that lobe); -1 when none
  double runner_up_offset_s = 0;
  long points = 0;       // grid points that had both signals at the peak
  double overlap_s = 0;  // the drive time they cover
  // "high" (r >= 0.3, the next peak 0.1 below it, a lobe of at most 6 s and 30 s of overlap), "low" otherwise.
  const char* confidence() const;
  std::vector<std::pair<double, double>> curve;  // (offset, r) at every offset searched
};

// Throws InputError when the drive's steering does not vary or the gaze has too few valid samples.
AlignResult estimate_gaze_offset(const Drive& drive, const RawGaze& gaze, const AlignOptions& o = {});

}  // namespace gd
