#include "core/infer/result_cache.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/model_file.hpp"
#include "core/util/checked.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'G', 'D', 'P', 'R', 'E', 'D', '1', '\n'};

struct Record {  // one frame, as stored (little-endian floats and ints)
  float deterministic, mc_mean, mc_var, drop_rate;
  std::int32_t network, mc_passes, gaze_fallback, reserved;
};
static_assert(sizeof(Record) == 32);

fs::path cache_path(const fs::path& dir, const std::string& key) {
  return dir / ".gazedrop" / ("predictions-" + key + ".bin");
}

}  // namespace

std::string model_identity(const fs::path& model) {
  // Of the whole content, so any change to the file changes the identity; read as a model file, so
  // a foreign or never-ending file is refused before it is read whole.
  return content_identity(nn::read_model_file_bytes(model));
}

std::string prediction_cache_key(const std::string& model_id, const std::string& label_hash, int passes,
                                 nn::DropoutVariant gaze) {
  return Fnv64()
      .add(model_id)
      .add("|")
      .add(label_hash)
      .add("|")
      .add(std::to_string(passes))
      .add("|")
      .add(std::string(nn::to_string(gaze)))
      .hex();
}

std::vector<FramePrediction> load_prediction_cache(const fs::path& dir, const std::string& key, long frames) {
  std::vector<FramePrediction> out(static_cast<std::size_t>(std::max(0L, frames)));
  const std::size_t head = sizeof kMagic + 16 + 8;
  // The size this drive's cache must have, computed without wrap-around; any other file is ignored
  // before it is read.
  const auto size = checked_add(head + 4, checked_mul(out.size(), sizeof(Record)).value_or(UINT64_MAX));
  std::string bytes;
  try {
    InputFile f = InputFile::open(cache_path(dir, key));
    if (!size || f.size() != *size) return out;
    bytes = f.read(static_cast<std::size_t>(*size));
  } catch (const InputError&) {
    return out;
  }
  if (bytes.size() != *size || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return out;
  if (bytes.compare(sizeof kMagic, 16, key) != 0) return out;
  std::int64_t n = 0;
  std::memcpy(&n, bytes.data() + sizeof kMagic + 16, 8);
  if (n != frames) return out;
  std::uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + bytes.size() - 4, 4);
  if (crc != crc32(bytes.data(), bytes.size() - 4)) return out;
  for (std::int64_t i = 0; i < n; ++i) {
    Record r;
    std::memcpy(&r, bytes.data() + head + static_cast<std::size_t>(i) * sizeof(Record), sizeof r);
    FramePrediction& p = out[static_cast<std::size_t>(i)];
    p.deterministic = r.deterministic;
    p.mc_mean = r.mc_mean;
    p.mc_var = r.mc_var;
    p.drop_rate = r.drop_rate;
    p.network = r.network;
    p.mc_passes = r.mc_passes;
    p.gaze_fallback = r.gaze_fallback != 0;
  }
  return out;
}

bool save_prediction_cache(const fs::path& dir, const std::string& key, std::span<const FramePrediction> results,
                           std::string* note) {
  fs::path folder = dir / ".gazedrop";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (!is_writable_directory(folder)) {
    if (note) *note = folder.string() + ": not writable; results are not cached";
    return false;
  }
  std::string bytes(kMagic, sizeof kMagic);
  bytes += key.substr(0, 16);
  bytes.resize(sizeof kMagic + 16, ' ');
  std::int64_t n = static_cast<std::int64_t>(results.size());
  bytes.append(reinterpret_cast<const char*>(&n), 8);
  for (const auto& p : results) {
    Record r{p.deterministic, p.mc_mean, p.mc_var, p.drop_rate, p.network, p.mc_passes, p.gaze_fallback ? 1 : 0, 0};
    bytes.append(reinterpret_cast<const char*>(&r), sizeof r);
  }
  std::uint32_t crc = crc32(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&crc), 4);
  try {
    atomic_write_file(cache_path(dir, key), bytes);
  } catch (const IoError& e) {
    if (note) *note = e.what();
    return false;
  }
  // Keep the 4 newest prediction caches of the drive.
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().rfind("predictions-", 0) == 0) files.push_back({e.last_write_time(ec), e.path()});
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 4; i < files.size(); ++i) fs::remove(files[i].second, ec);
  return true;
}

}  // namespace gd
