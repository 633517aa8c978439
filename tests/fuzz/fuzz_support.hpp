// Shared by the fuzz harnesses (docs/testing.md): a per-process scratch folder for readers that take
// a path, file writing, the CRC32 trailer that the binary formats end with, and the small fixed drive
// that the harnesses of one file of a drive put the fuzzed file into.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/drive/video_index.hpp"
#include "core/util/fs.hpp"
#include "core/util/problem.hpp"

namespace gd::fuzz {

// A folder of this process, made at first use, removed at exit.
const std::filesystem::path& scratch();
// scratch()/name, emptied (or made) first.
std::filesystem::path fresh_dir(const std::string& name);
void write_bytes(const std::filesystem::path& path, std::string_view bytes);
inline std::string_view as_view(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}
// bytes + their CRC32 (little-endian): lets the fuzzer reach the checks behind a format's CRC.
std::string with_crc32(std::string_view bytes);

// The fixed drive's files, as written by write_fixed_drive (frames "none").
inline constexpr long kFixedFrames = 3;
std::string fixed_drive_json();
std::string fixed_frames_csv();
std::string fixed_gaze_csv();
// Writes drive.json, frames.csv and gaze.csv of the fixed drive into a fresh scratch()/name.
std::filesystem::path write_fixed_drive(const std::string& name);

// The cache names the cache harnesses read (and make_fuzz_seeds writes).
inline constexpr const char* kGazeCacheModel = "0123456789abcdef-100";
inline constexpr const char* kPredictionKey = "0123456789abcdef";
// The video file the video_index harness's cache belongs to.
inline const gd::VideoStamp kVideoStamp{"video.avi", 123456, 1700000000000000000};

}  // namespace gd::fuzz

// Readers refuse bad input with these; anything else escaping a harness is a finding.
#define GD_FUZZ_EXPECTED_ERRORS   \
  catch (const gd::InputError&) { \
  }                               \
  catch (const gd::IoError&) {    \
  }
