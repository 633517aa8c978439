#include "core/drive/image_header.hpp"

#include <array>
#include <fstream>

namespace gd {

namespace {

std::optional<ImageHeader> fail(std::string* why, const char* text) {
  if (why) *why = text;
  return std::nullopt;
}

unsigned be16(const unsigned char* p) { return (unsigned{p[0]} << 8) | p[1]; }
unsigned long be32(const unsigned char* p) {
  return (static_cast<unsigned long>(p[0]) << 24) | (static_cast<unsigned long>(p[1]) << 16) |
         (static_cast<unsigned long>(p[2]) << 8) | p[3];
}

// Walks the JPEG marker segments up to the first start-of-frame (SOF0..SOF15 except DHT, JPG, DAC).
std::optional<ImageHeader> jpeg_size(std::ifstream& f, std::string* why) {
  f.seekg(2);
  for (int guard = 0; guard < 1000; ++guard) {
    unsigned char m[4];
    if (!f.read(reinterpret_cast<char*>(m), 2)) return fail(why, "the JPEG header is cut short");
    if (m[0] != 0xFF) return fail(why, "the JPEG header is corrupt (no marker)");
    unsigned char marker = m[1];
    while (marker == 0xFF) {  // fill bytes
      if (!f.read(reinterpret_cast<char*>(&marker), 1)) return fail(why, "the JPEG header is cut short");
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) return fail(why, "the JPEG has no frame header before its data");
    if (!f.read(reinterpret_cast<char*>(m), 2)) return fail(why, "the JPEG header is cut short");
    unsigned len = be16(m);
    if (len < 2) return fail(why, "the JPEG header is corrupt (bad segment length)");
    bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      unsigned char s[5];
      if (len < 7 || !f.read(reinterpret_cast<char*>(s), 5)) return fail(why, "the JPEG frame header is cut short");
      ImageHeader h{FrameKind::jpg, static_cast<int>(be16(s + 3)), static_cast<int>(be16(s + 1))};
      if (h.width == 0 || h.height == 0) return fail(why, "the JPEG frame header gives a zero size");
      return h;
    }
    f.seekg(len - 2, std::ios::cur);
  }
  return fail(why, "the JPEG header has too many segments");
}

}  // namespace

std::optional<ImageHeader> read_image_header(const std::filesystem::path& path, std::string* why) {
  // stat first: opening a FIFO (or a device) named by a log row would block or never end.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    return fail(why, "is not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(why, "cannot be opened");
  std::array<unsigned char, 24> b{};
  f.read(reinterpret_cast<char*>(b.data()), b.size());
  const auto got = static_cast<std::size_t>(f.gcount());
  f.clear();
  if (got >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return jpeg_size(f, why);
  static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (got >= 8 && std::equal(png_sig, png_sig + 8, b.begin())) {
    if (got < 24 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R')
      return fail(why, "the PNG header is cut short or corrupt");
    ImageHeader h{FrameKind::png, static_cast<int>(be32(b.data() + 16)), static_cast<int>(be32(b.data() + 20))};
    if (h.width <= 0 || h.height <= 0) return fail(why, "the PNG header gives a zero size");
    return h;
  }
  return fail(why, got == 0 ? "is empty" : "is neither a JPEG nor a PNG");
}

}  // namespace gd
