// `import udacity LOG --out DRIVE --force`: the driving_log.csv, beside an IMG/ folder of three tiny
// frames whose names the seeds use, so that accepted logs go on to write the drive.
#include <opencv2/imgcodecs.hpp>

#include "core/import/udacity.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {
std::filesystem::path make_log_dir() {
  auto dir = gd::fuzz::fresh_dir("udacity");
  std::filesystem::create_directory(dir / "IMG");
  const cv::Mat img(4, 8, CV_8UC3, cv::Scalar(40, 90, 160));
  for (const char* name : {"center_2016_12_01_13_30_48_287.jpg", "center_2016_12_01_13_30_48_389.jpg",
                           "left_2016_12_01_13_30_48_287.jpg", "center_2016_12_01_13_30_48_490.png"})
    cv::imwrite((dir / "IMG" / name).string(), img);
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = make_log_dir();
  gd::UdacityOptions o;
  o.log = dir / "driving_log.csv";
  o.out = dir / "out";
  o.force = true;
  o.skip_missing = size % 2 == 1;  // both ways of treating missing images, without spending a byte
  write_bytes(o.log, as_view(data, size));
  try {
    (void)gd::import_udacity(o);
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
