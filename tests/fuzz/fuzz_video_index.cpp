// A video drive's index cache (.gazedrop/video-index.bin, docs/drive-format.md) without its FNV-64
// trailer: the harness appends it, so that mutations reach the fields behind the checksum. A parsed
// index is used as the frame source uses it.
#include "core/drive/video_index.hpp"
#include "core/util/hash.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(gd::fuzz::as_view(data, size));
  const std::uint64_t sum = gd::Fnv64().add(bytes).value();
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  if (auto ix = gd::parse_video_index(bytes, gd::fuzz::kVideoStamp)) {
    for (long f = 0; f < ix->frame_count() && f < 64; ++f) {
      if (ix->frame_at_pts(ix->pts_ms[static_cast<std::size_t>(f)]) < 0) __builtin_trap();  // its own times
      (void)ix->next_key_after(f);
    }
  }
  return 0;
}
