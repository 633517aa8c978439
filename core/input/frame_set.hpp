// Which frames train which network, and which frames validate and test (docs/training.md):
// the follow network learns frames outside overtake segments, the overtake network frames inside;
// frames in exclude segments are left out, recovery frames kept. Seen tracks train and validate
// (a track with several drives validates on its last drive by folder name, a track with one drive
// on its last 15%); unseen tracks test. Then the prepared inputs: every used frame decoded,
// cropped and resized once.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/drive/dataset.hpp"
#include "core/drive/drive.hpp"
#include "core/input/gaze_provider.hpp"
#include "core/labels/segments.hpp"
#include "core/nn/input_spec.hpp"

namespace gd {

enum class SampleSplit { train, val, test };
const char* to_string(SampleSplit s);
enum class NetworkKind { follow = 0, overtake = 1 };
const char* to_string(NetworkKind n);

struct DriveInput {
  const Drive* drive = nullptr;
  Segments segments;
  TrackSplit track_split = TrackSplit::seen;
  bool train_only = false;  // every frame trains (aggregated drives: never validation, never test)
};

struct FrameRef {
  int drive = 0;  // index into the DriveInput list
  long frame = 0;
  float steering = 0;
  NetworkKind network = NetworkKind::follow;
  SampleSplit split = SampleSplit::train;
  bool recovery = false;
  // Keys this frame's augmentation and dropout masks, and its shard (core/train/shards.hpp): its
  // position in the list the frames were enumerated into, kept when others are dropped.
  std::uint32_t key = 0;
};

struct FrameSetOptions {
  double val_fraction = 0.15;  // of each seen drive, when a seen track has a single drive
};

// All usable frames of the drives, in drive order then frame order.
std::vector<FrameRef> enumerate_frames(const std::vector<DriveInput>& drives, const FrameSetOptions& o = {});
struct FrameSetCounts {
  long frames[3][2] = {};  // [split][network]
  long excluded = 0, recovery = 0;
};
FrameSetCounts count_frames(const std::vector<FrameRef>& refs, long excluded);
long excluded_frame_count(const std::vector<DriveInput>& drives);

// Decoded, cropped, resized 8-bit inputs and gaze maps (scaled to max 255) for a list of frames;
// each frame costs width*height + map_width*map_height bytes. Frames whose image cannot be decoded
// are dropped and reported.
class PreparedFrames {
 public:
  // A gaze map stored as the network reads it: 8-bit, scaled so that its maximum is 255.
  static void store_map(const cv::Mat& map, std::uint8_t* out);
  using ProgressFn = std::function<void(long done, long total)>;
  static PreparedFrames build(const std::vector<DriveInput>& drives, std::vector<FrameRef> refs,
                              const nn::InputSpec& spec, const GazeProvider& gaze, Problems& problems,
                              const ProgressFn& progress = nullptr, const std::atomic<bool>* cancel = nullptr,
                              int threads = 2);
  // One frame outside any drive (closed-loop driving): `frame` is 8-bit gray or BGR at full size,
  // `gaze` its map for the variant (empty map: constant G).
  static PreparedFrames single(const nn::InputSpec& spec, const cv::Mat& frame, const FrameGaze& gaze, FrameRef ref);

  std::size_t size() const { return refs_.size(); }
  const std::vector<FrameRef>& refs() const { return refs_; }
  const nn::InputSpec& spec() const { return spec_; }
  const std::uint8_t* image(std::size_t i) const { return images_.data() + i * image_bytes(); }
  // nullptr for a constant map (uniform variant).
  const std::uint8_t* gaze(std::size_t i) const { return has_maps_ ? maps_.data() + i * map_bytes() : nullptr; }
  bool gaze_fallback(std::size_t i) const { return fallback_[i]; }
  long fallback_count() const;
  std::size_t image_bytes() const { return static_cast<std::size_t>(spec_.width * spec_.height); }
  std::size_t map_bytes() const { return static_cast<std::size_t>(spec_.map_width * spec_.map_height); }
  // Indices of the frames of one split and network.
  std::vector<std::size_t> select(SampleSplit split, NetworkKind network) const;

 private:
  std::vector<FrameRef> refs_;
  nn::InputSpec spec_;
  bool has_maps_ = false;
  std::vector<std::uint8_t> images_, maps_;
  std::vector<bool> fallback_;
};

}  // namespace gd
