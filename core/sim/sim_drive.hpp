// Making drives: one simulated drive (scenario + expert + gaze model, frame by frame through the
// step API) written as a drive folder through DriveWriter, and a whole dataset of drives
// (<track>_<trial> folders plus dataset.json) as `gazedrop sim` makes it. Deterministic: the same
// specification gives byte-identical folders.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/sim/expert.hpp"
#include "core/sim/scenario.hpp"

namespace gd {
class DriveWriter;
}

namespace gd::sim {

struct DriveSpec {
  std::string track = "T1";
  int trial = 1;
  std::uint64_t seed = 1;  // the run's seed; the drive's own seed mixes in track and trial
  double seconds = 60;
  double fps = 20;
  TrafficDensity traffic = TrafficDensity::light;
  double recovery = 0;  // fraction of frames in recovery episodes
  int width = 320, height = 160;
};

// Per frame: the row written to frames.csv and what the simulator knew (for tests and reports).
struct FrameLog {
  FrameRow row;
  EgoStatus status;
  DriverIntent intent;
};

struct DriveLog {
  std::vector<FrameLog> frames;  // empty unless asked for (keep_frames)
  long frame_count = 0, overtake_frames = 0;
  double steering_min = 0, steering_max = 0;
  std::vector<GazeSample> gaze;
  std::vector<long> gaze_target_counts;  // samples per GazeTarget
  int overtakes = 0;                     // completed manoeuvres
  long recovery_frames = 0;
  int off_road = 0, collisions = 0;
};

// The drive folder name: "T1_01".
std::string drive_name(const std::string& track, int trial);
// The drive's own seed, from the run's seed, the track and the trial.
std::uint64_t drive_seed(std::uint64_t run_seed, const std::string& track, int trial);

// Simulates one drive. With `writer`, every frame is rendered and written (images, rows, gaze);
// without, nothing is rendered (fast, for tests of the driving). `track` may be shared between
// drives (it must be spec.track and long enough); `progress` gets (frame, frames). The per-frame
// log is kept only with `keep_frames` (long drives need no copy of every frame's state).
DriveLog simulate_drive(const DriveSpec& spec, DriveWriter* writer, std::shared_ptr<const Track> track = nullptr,
                        const std::function<void(long, long)>& progress = {}, bool keep_frames = true);

// Road needed for a drive of this length on this track, m.
double road_length_for(const DriveSpec& spec);

struct DatasetSpec {
  std::filesystem::path out;
  std::vector<std::string> tracks = {"T1", "T2", "T3", "T4", "T5"};
  int trials = 1;
  DriveSpec drive;  // track and trial are filled in per drive
  bool force = false;
  std::string source;  // recorded in every drive.json ("gazedrop sim ...")
  int png_compression = 9;
};

struct DatasetDrive {
  std::string name, track;
  long frames = 0;
  int overtakes = 0;
  long overtake_frames = 0, recovery_frames = 0;
  double steering_min = 0, steering_max = 0;
  long gaze_samples = 0, gaze_valid = 0;
};

// Writes the drives and DIR/dataset.json (seen T1, T2; unseen T3, T4, T5; an existing file's
// model entries are kept). Refuses (InputError) a non-empty DIR without `force`; with it, the
// drives it writes replace those of the same name and other files are left alone -- but a drive
// folder holding labels (labels.json, labels.journal) or open in an editor is never replaced:
// that is refused before anything is written.
std::vector<DatasetDrive> generate_dataset(const DatasetSpec& spec,
                                           const std::function<void(const std::string&, long, long)>& progress = {});

}  // namespace gd::sim
