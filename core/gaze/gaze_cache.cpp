#include "core/gaze/gaze_cache.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/drive/video_index.hpp"
#include "core/util/checked.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "core/util/huge_pages.hpp"
#include "core/util/json_parse.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'G', 'D', 'G', 'A', 'Z', 'E', '2', '\n'};
constexpr const char* kFormat = "gazedrop-estimated-gaze/2";
constexpr const char* kPrefix = "estimated-gaze-";
constexpr std::size_t kKeep = 3;

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint32_t get_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

struct CacheHeader {
  std::string format, model, model_file, drive_stamp;
  long frames = -1;
  int width = 0, height = 0;
};

constexpr std::size_t kMaxHeader = 1u << 20;  // the JSON header gazedrop writes is ~200 bytes

// The JSON header; none with the reason when it is not one gazedrop wrote.
std::optional<CacheHeader> parse_header(std::string_view text, std::string& why) {
  CacheHeader c;
  try {
    const auto j = parse_json(text, "", 0);
    if (!j.is_object() || j.value("format", "") != kFormat) {
      why = "another cache format";
      return std::nullopt;
    }
    c.model = j.at("model").get<std::string>();
    c.model_file = j.value("model_file", "");
    c.drive_stamp = j.at("drive_stamp").get<std::string>();
    // Range-checked before narrowing: a huge claim must not become a small size.
    const auto& f = j.at("frames");
    const auto& w = j.at("width");
    const auto& h = j.at("height");
    if (!f.is_number_integer() || !w.is_number_integer() || !h.is_number_integer() || f.get<std::int64_t>() < 0 ||
        f.get<std::int64_t>() > max_frame_count || w.get<std::int64_t>() < 1 || w.get<std::int64_t>() > 4096 ||
        h.get<std::int64_t>() < 1 || h.get<std::int64_t>() > 4096) {
      why = "damaged (map size)";
      return std::nullopt;
    }
    c.frames = static_cast<long>(f.get<std::int64_t>());
    c.width = static_cast<int>(w.get<std::int64_t>());
    c.height = static_cast<int>(h.get<std::int64_t>());
  } catch (const nlohmann::json::exception&) {
    why = "damaged (header)";
    return std::nullopt;
  } catch (const InputError&) {
    why = "damaged (header)";
    return std::nullopt;
  }
  return c;
}

// The file size that a header claims: magic, u32, header, presence bytes, maps, CRC32.
std::optional<std::uint64_t> claimed_size(std::uint64_t header_len, const CacheHeader& c) {
  const std::uint64_t n = static_cast<std::uint64_t>(c.frames);
  const auto values = checked_mul(n, static_cast<std::uint64_t>(c.width) * static_cast<std::uint64_t>(c.height));
  const auto value_bytes = values ? checked_mul(*values, 2) : std::nullopt;
  const auto with_present = value_bytes ? checked_add(*value_bytes, n) : std::nullopt;
  return with_present ? checked_add(*with_present, sizeof kMagic + 4 + header_len + 4) : std::nullopt;
}

// Parses one cache file; none with the reason when it is not a valid cache of this drive.
std::optional<EstimatedGazeMaps> parse(const std::string& bytes, const std::string& stamp, long frames,
                                       std::string& why) {
  if (bytes.size() < sizeof kMagic + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    why = "not an estimated-gaze cache (magic)";
    return std::nullopt;
  }
  if (get_u32(bytes, bytes.size() - 4) != crc32(bytes.data(), bytes.size() - 4)) {
    why = "damaged (CRC32 mismatch)";
    return std::nullopt;
  }
  const std::size_t h = get_u32(bytes, sizeof kMagic);
  if (!fits(sizeof kMagic + 4, h, bytes.size() - 4)) {
    why = "damaged (header length)";
    return std::nullopt;
  }
  auto header = parse_header(std::string_view(bytes).substr(sizeof kMagic + 4, h), why);
  if (!header) return std::nullopt;
  EstimatedGazeMaps m;
  m.model_identity = header->model;
  m.model_file = header->model_file;
  m.drive_stamp = header->drive_stamp;
  m.frames = header->frames;
  m.width = header->width;
  m.height = header->height;
  if (m.drive_stamp != stamp || m.frames != frames) {
    why = "stale (the drive changed since it was written)";
    return std::nullopt;
  }
  const auto size = claimed_size(h, *header);
  if (!size || bytes.size() != *size) {
    why = "damaged (size)";
    return std::nullopt;
  }
  const std::size_t n = static_cast<std::size_t>(m.frames), per = static_cast<std::size_t>(m.width) * m.height;
  const std::size_t at = sizeof kMagic + 4 + h;
  m.present.assign(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                   bytes.begin() + static_cast<std::ptrdiff_t>(at + n));
  assign_zeros_on_huge_pages(m.values, n * per);
  std::memcpy(m.values.data(), bytes.data() + at + n, 2 * n * per);  // little-endian bfloat16
  return m;
}

// The bytes of a cache file, read only as far as its header allows: a file whose size differs from
// what its header claims (or that is not a regular file) is refused before the maps are read.
std::optional<std::string> read_cache_bytes(const fs::path& path, std::string& why) {
  try {
    InputFile f = InputFile::open(path);
    std::string bytes = f.read(sizeof kMagic + 4);
    if (bytes.size() < sizeof kMagic + 4 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
      why = "not an estimated-gaze cache (magic)";
      return std::nullopt;
    }
    const std::size_t h = get_u32(bytes, sizeof kMagic);
    if (h > kMaxHeader || !fits(sizeof kMagic + 4, h, f.size())) {
      why = "damaged (header length)";
      return std::nullopt;
    }
    bytes += f.read(h);
    auto header = parse_header(std::string_view(bytes).substr(sizeof kMagic + 4), why);
    if (!header) return std::nullopt;
    const auto size = claimed_size(h, *header);
    if (!size || *size != f.size() || *size > default_max_file_bytes) {
      why = "damaged (size)";
      return std::nullopt;
    }
    bytes += f.read(static_cast<std::size_t>(*size - bytes.size()));
    return bytes;
  } catch (const InputError&) {
    why = "unreadable";
    return std::nullopt;
  }
}

std::vector<fs::path> cache_files_newest_first(const fs::path& drive_dir) {
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(drive_dir / ".gazedrop", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kPrefix, 0) == 0 && e.path().extension() == ".bin")
      files.push_back({e.last_write_time(ec), e.path()});
  }
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second > b.second; });
  std::vector<fs::path> out;
  for (auto& f : files) out.push_back(f.second);
  return out;
}

}  // namespace

EstimatedGazeMaps::EstimatedGazeMaps(std::string identity, std::string file, const Drive& drive, int w, int h)
    : model_identity(std::move(identity)),
      model_file(std::move(file)),
      drive_stamp(drive_content_stamp(drive)),
      frames(drive.frame_count()),
      width(w),
      height(h),
      present(static_cast<std::size_t>(drive.frame_count()), 0) {
  // Hundreds of MB for a long drive, written once: fault them in 2 MB pages (core/util/huge_pages.hpp).
  assign_zeros_on_huge_pages(values, static_cast<std::size_t>(drive.frame_count()) * w * h);
}

long EstimatedGazeMaps::count() const { return static_cast<long>(std::count(present.begin(), present.end(), 1)); }

cv::Mat EstimatedGazeMaps::map(long frame) const {
  if (!has(frame)) return {};
  const std::size_t per = static_cast<std::size_t>(width) * height;
  const std::uint16_t* src = values.data() + static_cast<std::size_t>(frame) * per;
  cv::Mat out(height, width, CV_32F);
  float* dst = out.ptr<float>();
  for (std::size_t i = 0; i < per; ++i) {
    const std::uint32_t bits = static_cast<std::uint32_t>(src[i]) << 16;
    std::memcpy(dst + i, &bits, 4);
  }
  return out;
}

void EstimatedGazeMaps::set(long frame, const cv::Mat& map) {
  if (frame < 0 || frame >= frames || map.type() != CV_32F || map.rows != height || map.cols != width) return;
  const std::size_t per = static_cast<std::size_t>(width) * height;
  std::uint16_t* dst = values.data() + static_cast<std::size_t>(frame) * per;
  for (int y = 0; y < height; ++y) {
    const float* src = map.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const float v = std::isfinite(src[x]) ? std::clamp(src[x], 0.0f, 1.0f) : 0.0f;
      std::uint32_t bits;
      std::memcpy(&bits, &v, 4);
      bits += 0x7FFFu + ((bits >> 16) & 1u);  // round to nearest even (v is finite and in [0, 1]: no overflow)
      dst[static_cast<std::size_t>(y) * width + x] = static_cast<std::uint16_t>(bits >> 16);
    }
  }
  present[static_cast<std::size_t>(frame)] = 1;
}

std::string drive_content_stamp(const Drive& drive) {
  Fnv64 h;
  h.add_value(drive.frame_count()).add_value(drive.meta().width).add_value(drive.meta().height);
  for (const auto& r : drive.frames()) h.add_value(r.t).add_value(r.steering);
  if (drive.is_video()) {
    const VideoStamp v = video_stamp(drive.frame_path(0));
    h.add(v.name).add_value(v.size).add_value(v.mtime_ns);
  } else if (drive.has_images()) {
    std::error_code ec;
    for (long f = 0; f < drive.frame_count(); ++f) {
      const auto size = fs::file_size(drive.frame_path(f), ec);
      h.add_value(ec ? std::uintmax_t(0) : size);
    }
  }
  return h.hex();
}

fs::path estimated_gaze_cache_path(const fs::path& drive_dir, const std::string& model_identity) {
  return drive_dir / ".gazedrop" / (std::string(kPrefix) + model_identity + ".bin");
}

std::optional<EstimatedGazeMaps> read_estimated_gaze_cache(const Drive& drive, const std::string& model_identity,
                                                           std::string* why) {
  const fs::path path = estimated_gaze_cache_path(drive.path(), model_identity);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (why) *why = "no estimated maps cached for this gaze model";
    return std::nullopt;
  }
  std::string reason;
  std::optional<EstimatedGazeMaps> m;
  if (auto bytes = read_cache_bytes(path, reason))
    m = parse(*bytes, drive_content_stamp(drive), drive.frame_count(), reason);
  if (m && m->model_identity != model_identity) {
    m.reset();
    reason = "written for another gaze model";
  }
  if (!m && why) *why = path.string() + ": " + reason + "; ignored";
  return m;
}

std::optional<EstimatedGazeMaps> read_newest_estimated_gaze_cache(const Drive& drive, std::string* why) {
  const std::string stamp = drive_content_stamp(drive);
  std::string last;
  for (const auto& path : cache_files_newest_first(drive.path())) {
    std::string reason;
    if (auto bytes = read_cache_bytes(path, reason))
      if (auto m = parse(*bytes, stamp, drive.frame_count(), reason)) return m;
    last = path.string() + ": " + reason + "; ignored";
  }
  if (why) *why = last.empty() ? "no estimated gaze maps cached in the drive's .gazedrop/" : last;
  return std::nullopt;
}

bool write_estimated_gaze_cache(const Drive& drive, const EstimatedGazeMaps& m, std::string* note) {
  const fs::path folder = drive.path() / ".gazedrop";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (!is_writable_directory(folder)) {
    if (note) *note = folder.string() + ": cannot be written; the estimated maps of this drive are not cached";
    return false;
  }
  const nlohmann::json header = {
      {"format", kFormat},  {"model", m.model_identity}, {"model_file", m.model_file}, {"drive_stamp", m.drive_stamp},
      {"frames", m.frames}, {"width", m.width},          {"height", m.height}};
  const std::string h = header.dump();
  // The maps (most of the file: 16 KB a frame at 128 x 64) go to the file from where they are, not
  // through a copy of the whole file in one string.
  std::string head(kMagic, sizeof kMagic);
  put_u32(head, static_cast<std::uint32_t>(h.size()));
  head += h;
  const std::string_view present(reinterpret_cast<const char*>(m.present.data()), m.present.size());
  const std::string_view values(reinterpret_cast<const char*>(m.values.data()), 2 * m.values.size());
  std::string tail;
  put_u32(tail,
          crc32(values.data(), values.size(), crc32(present.data(), present.size(), crc32(head.data(), head.size()))));
  const std::string_view pieces[] = {head, present, values, tail};
  // A folder that takes files but fails while writing one (a full disk) is an error, not a skip:
  // IoError, and the temporary file is gone (atomic_write_file).
  atomic_write_file(estimated_gaze_cache_path(drive.path(), m.model_identity), pieces);
  const auto files = cache_files_newest_first(drive.path());
  for (std::size_t i = kKeep; i < files.size(); ++i) fs::remove(files[i], ec);
  return true;
}

}  // namespace gd
