// A recorded gaze map (gaze_maps/000001.png) of the fixed drive, read as the real gaze map of frame 1.
#include "tests/fuzz/drive_open.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = write_fixed_drive("drive");
  std::filesystem::create_directory(dir / "gaze_maps");
  write_bytes(dir / "gaze_maps" / "000001.png", as_view(data, size));
  open_drive(dir);
  return 0;
}
