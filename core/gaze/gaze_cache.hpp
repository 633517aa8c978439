// The estimated gaze maps of a drive cached in `<drive>/.gazedrop/` by `gazedrop gaze estimate` (and read
// by the TUI, exports, `gaze eval`, `train --variant estimated` and `eval --test-gaze estimated`): one file
// per (drive, gaze model), `estimated-gaze-<model identity>.bin`, holding every frame's map as bfloat16
// (the top 16 bits of the float32, rounded: 8 significant bits, float32's range). 8-bit values were
// tried first: they turn the sigmoid's small tails into zeros, and the KL divergence, which takes
// log(Q / P), came out 2-3x worse from the cache than from the model; IEEE half floats still flush
// values below 6e-8 to zero. A cache is keyed by the gaze model's identity (content_identity of its file) and stamped
// with the drive's content (frame count, size, times, steering, image file sizes), so a stale cache (another model, a
// re-recorded drive) is never used; a damaged one fails its CRC32 and is ignored. `.gazedrop/` is a cache: deleting it
// loses nothing that `gaze estimate` cannot remake.
//
// Layout (little-endian): magic "GDGAZE2\n" (8 bytes); u32 H; H bytes of JSON {"format":
// "gazedrop-estimated-gaze/2", "model": identity, "model_file": name, "drive_stamp", "frames": N,
// "width": W, "height": Hm}; N bytes, 1 where the frame has a map; N*W*Hm bfloat16 values (u16 each), the
// maps in frame order, row-major, the network's output m in [0,1] (0 for frames without a map);
// u32 CRC32 of every byte before it.
#pragma once
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"

namespace gd {

struct EstimatedGazeMaps {
  std::string model_identity;  // of the gaze model file (content_identity)
  std::string model_file;      // its file name, for messages
  std::string drive_stamp;     // drive_content_stamp() when written
  long frames = 0;
  int width = 0, height = 0;
  std::vector<std::uint8_t> present;  // per frame
  std::vector<std::uint16_t> values;  // frames * width * height, bfloat16 bits

  EstimatedGazeMaps() = default;
  EstimatedGazeMaps(std::string identity, std::string file, const Drive& drive, int width, int height);
  bool has(long frame) const { return frame >= 0 && frame < frames && present[static_cast<std::size_t>(frame)]; }
  long count() const;  // frames with a map
  // CV_32F height x width in [0, 1]; empty when the frame has none.
  cv::Mat map(long frame) const;
  // Stores a CV_32F map of this size (values clamped to [0, 1], non-finite as 0, rounded to bfloat16).
  void set(long frame, const cv::Mat& map);
};

// A hash of what the estimates depend on: frame count, image size, each frame's time and steering and
// the size of its image file. Copying a drive keeps it; re-recording or re-importing changes it.
std::string drive_content_stamp(const Drive& drive);
std::filesystem::path estimated_gaze_cache_path(const std::filesystem::path& drive_dir,
                                                const std::string& model_identity);

// The drive's cached maps of that model, or none with the reason in `why` (missing, stale, damaged).
std::optional<EstimatedGazeMaps> read_estimated_gaze_cache(const Drive& drive, const std::string& model_identity,
                                                           std::string* why = nullptr);
// The newest valid cache of any model (when the user names none).
std::optional<EstimatedGazeMaps> read_newest_estimated_gaze_cache(const Drive& drive, std::string* why = nullptr);
// Writes atomically and keeps the 3 newest gaze caches of the drive. False, with `note`, when the cache
// folder cannot be written (a read-only drive): the caller skips the drive. IoError when writing the
// file fails (a full disk): nothing of it is left.
bool write_estimated_gaze_cache(const Drive& drive, const EstimatedGazeMaps& maps, std::string* note = nullptr);

}  // namespace gd
