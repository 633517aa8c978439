#include "tests/fuzz/fuzz_support.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "core/util/hash.hpp"

namespace gd::fuzz {

namespace fs = std::filesystem;

namespace {
struct Scratch {
  fs::path path;
  pid_t owner = 0;
  Scratch() {
    std::string tmpl = (fs::temp_directory_path() / "gazedrop-fuzz-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("fuzz: cannot make a scratch folder");
    path = tmpl;
    owner = getpid();
  }
  ~Scratch() {
    std::error_code ec;
    if (getpid() == owner) fs::remove_all(path, ec);  // not from a forked child
  }
};
}  // namespace

const fs::path& scratch() {
  static Scratch s;
  return s.path;
}

fs::path fresh_dir(const std::string& name) {
  fs::path p = scratch() / name;
  std::error_code ec;
  fs::remove_all(p, ec);
  fs::create_directories(p);
  return p;
}

void write_bytes(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
}

std::string with_crc32(std::string_view bytes) {
  std::string s(bytes);
  const std::uint32_t c = crc32(bytes.data(), bytes.size());
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((c >> (8 * i)) & 0xFF));
  return s;
}

std::string fixed_drive_json() {
  return R"({"format": "gazedrop-drive/1", "name": "F", "track": "T1", "fps": 10.0, "frame_count": 3,
 "width": 32, "height": 16, "frames": "none", "steering_unit": "deg", "source": "fuzz"})";
}
std::string fixed_frames_csv() {
  return "frame,t,steering,speed,overtake_button\n0,0,0.5,10,0\n1,0.1,-1,10,1\n2,0.2,2,11,1\n";
}
std::string fixed_gaze_csv() { return "t,x,y,valid\n0,0.5,0.5,1\n0.05,0.4,0.6,1\n0.1,,,0\n0.2,0.3,0.3,1\n"; }

fs::path write_fixed_drive(const std::string& name) {
  fs::path d = fresh_dir(name);
  write_bytes(d / "drive.json", fixed_drive_json());
  write_bytes(d / "frames.csv", fixed_frames_csv());
  write_bytes(d / "gaze.csv", fixed_gaze_csv());
  return d;
}

}  // namespace gd::fuzz
