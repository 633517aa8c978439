// Writes a closed-loop episode as a drive folder that the TUI opens and training reads: the frames,
// the expert's steering as the reference label (what a human would have given in the state the policy
// drove into), the overtake command, the policy's commands in closed_loop.csv, and each infraction as
// an exclude segment (the second before it) so that training leaves the crash out
// (docs/closed-loop.md, "Recording").
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/model_policy.hpp"
#include "core/drive/drive_writer.hpp"
#include "core/sim/closed_loop.hpp"

namespace gd::app {

// "T3_e01" for episode 0 on T3.
std::string episode_name(const std::string& track, int episode);

// What drive.json says of the recording.
struct RecordingInfo {
  std::string source;  // the command that drove
  std::string policy;  // the model file, or expert / zero
  std::string traffic;
};

class EpisodeRecorder {
 public:
  // `model` (optional) gives the predictions of closed_loop.csv. The config must have the eye tracker on.
  EpisodeRecorder(const std::filesystem::path& dir, const RecordingInfo& info, const sim::ClosedLoopConfig& c,
                  int episode, const ModelPolicy* model, bool force);
  void frame(const sim::ClosedLoopFrame& f);
  void finish(std::vector<GazeSample> gaze);

 private:
  std::filesystem::path dir_;
  double fps_;
  const ModelPolicy* model_;
  std::unique_ptr<DriveWriter> writer_;
  std::vector<bool> overtake_;
  std::vector<long> infractions_;
  std::string table_;
};

}  // namespace gd::app
