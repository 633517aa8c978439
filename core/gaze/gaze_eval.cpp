#include "core/gaze/gaze_eval.hpp"

#include <algorithm>
#include <map>

namespace gd {

void MeanKlCc::add(const KlCc& v) {
  ++frames;
  kl_sum += v.kl;
  cc_sum += v.cc;
  cc_undefined += v.cc_undefined ? 1 : 0;
}

void MeanKlCc::add(const MeanKlCc& o) {
  frames += o.frames;
  cc_undefined += o.cc_undefined;
  kl_sum += o.kl_sum;
  cc_sum += o.cc_sum;
}

std::optional<double> MeanKlCc::kl() const {
  if (frames == 0) return std::nullopt;
  return kl_sum / static_cast<double>(frames);
}

std::optional<double> MeanKlCc::cc() const {
  if (frames == 0) return std::nullopt;
  return cc_sum / static_cast<double>(frames);
}

void GazeEvalGroup::add(const GazeEvalGroup& o) {
  drives += o.drives;
  frames += o.frames;
  frames_with_gaze += o.frames_with_gaze;
  frames_without_gaze += o.frames_without_gaze;
  frames_unreadable += o.frames_unreadable;
  blob.add(o.blob);
  estimated.add(o.estimated);
}

GazeEvalResult evaluate_gaze(const std::vector<std::filesystem::path>& drive_dirs, const Dataset* dataset,
                             const GazeEvalOptions& options, const GazeEvalProgress& progress) {
  GazeEvalResult result;
  std::vector<Drive> drives;
  for (const auto& dir : drive_dirs) {
    Problems p;
    try {
      drives.push_back(Drive::open(dir, p, 4u << 20));  // images are never decoded here
    } catch (const InputError&) {
      ++result.drives_failed;
      result.problems.append(p);
    }
  }
  long total = 0, done = 0;
  for (const auto& d : drives) total += d.frame_count();

  std::map<std::string, GazeEvalTrack> tracks;
  FrameGazeStatsCalculator calc(options.stats);
  for (const auto& d : drives) {
    const std::string& track = d.meta().track;
    GazeEvalTrack& t = tracks[track];
    t.name = track;
    t.split = dataset ? dataset->split_of(track) : TrackSplit::seen;
    GazeEvalGroup& g = t.result;
    ++g.drives;
    g.frames += d.frame_count();
    auto estimated = open_estimated_gaze(d, options.gaze_model);
    const std::string note = estimated->description();
    if (std::find(result.estimated_notes.begin(), result.estimated_notes.end(), note) == result.estimated_notes.end())
      result.estimated_notes.push_back(note);
    for (long f = 0; f < d.frame_count(); ++f) {
      try {
        FrameGazeStats s = calc.frame(d, f, estimated.get());
        if (!s.has_real) {
          ++g.frames_without_gaze;
        } else {
          ++g.frames_with_gaze;
          g.blob.add(*s.vs_blob);
          if (s.vs_estimated) g.estimated.add(*s.vs_estimated);
        }
      } catch (const InputError& e) {
        ++g.frames_unreadable;
        for (Problem p : e.problems().items()) {
          p.severity = Severity::warning;  // the frame is skipped and counted; the others still count
          result.problems.add(p);
        }
      }
      if (progress) progress(++done, total, d.folder_name());
    }
  }
  for (auto& [name, t] : tracks) {
    (t.split == TrackSplit::seen ? result.seen : result.unseen).add(t.result);
    result.tracks.push_back(t);
  }
  std::stable_sort(result.tracks.begin(), result.tracks.end(), [](const GazeEvalTrack& a, const GazeEvalTrack& b) {
    return a.split == TrackSplit::seen && b.split == TrackSplit::unseen;
  });
  return result;
}

}  // namespace gd
