// The estimated-gaze cache of the fixed drive (.gazedrop/estimated-gaze-<model>.bin), without its CRC32
// trailer (the harness appends it, docs/testing.md); read for its model and as the newest cache.
#include "core/gaze/gaze_cache.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = write_fixed_drive("drive");
  static const gd::Drive drive = [] {
    gd::Problems p;
    return gd::Drive::open(dir, p);
  }();
  const auto path = gd::estimated_gaze_cache_path(dir, kGazeCacheModel);
  std::filesystem::create_directories(path.parent_path());
  write_bytes(path, with_crc32(as_view(data, size)));
  try {
    std::string why;
    for (auto m : {gd::read_estimated_gaze_cache(drive, kGazeCacheModel, &why),
                   gd::read_newest_estimated_gaze_cache(drive, &why)})
      if (m)
        for (long f = 0; f < m->frames; ++f) (void)m->map(f);
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
