// drive.json of a drive whose other files are fixed and valid.
#include "tests/fuzz/drive_open.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = write_fixed_drive("drive");
  write_bytes(dir / "drive.json", as_view(data, size));
  open_drive(dir);
  return 0;
}
