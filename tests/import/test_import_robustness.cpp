// No input crashes an importer: each fixture cut at every length and mutated at random (bytes
// replaced, deleted, duplicated; separators and digits swapped) either imports or is refused with
// an InputError. Run under -DGAZEDROP_SANITIZE=ON this also checks memory safety. Deterministic seed.
#include <random>

#include "core/import/udacity.hpp"
#include "tests/import/import_test_support.hpp"

using namespace gd;
using namespace gd::test;

namespace {

std::string mutate(std::string s, std::mt19937& rng) {
  static const char pool[] = ",;\t \r\n\"().-+e0123456789nNaAxX\xff";
  std::uniform_int_distribution<int> kind(0, 4), pick(0, static_cast<int>(sizeof pool) - 2);
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    std::size_t at = rng() % s.size();
    switch (kind(rng)) {
      case 0:
        s[at] = pool[pick(rng)];
        break;
      case 1:
        s.erase(at, 1 + rng() % 8);
        break;
      case 2:
        s.insert(at, s.substr(at, 1 + rng() % 40));
        break;
      case 3:
        s.insert(at, 1, pool[pick(rng)]);
        break;
      default:
        s.resize(at);
        break;
    }
  }
  return s;
}

// Returns how many variants were refused; any other exception or a crash fails the test.
int exercise(GazeFormat f, const std::string& fixture, GazeReadOptions o = {}) {
  TempDir tmp;
  const std::string good = fixture_text(fixture);
  std::mt19937 rng(12345);
  int refused = 0;
  long serial = 0;
  auto attempt = [&](const std::string& text) {
    // A new file each time: rewriting one (truncate + close) makes ext4 flush it, 3 ms a variant.
    std::string path = write_variant(tmp, "in" + std::to_string(serial++), text);
    try {
      ImportReport r;
      RawGaze g = read_gaze_file(f, path, o, r);
      check_gaze_times(g, path);
      for (const auto& s : g.samples)
        if (s.valid) {
          EXPECT_TRUE(s.x >= 0 && s.x <= 1 && s.y >= 0 && s.y <= 1) << fixture << ": " << text;
        }
    } catch (const InputError&) {
      ++refused;
    }
    std::filesystem::remove(path);
  };
  for (std::size_t n = 0; n <= good.size(); ++n) attempt(good.substr(0, n));
  for (int i = 0; i < 400; ++i) attempt(mutate(good, rng));
  return refused;
}

TEST(ImportRobustness, GazeReadersNeverCrash) {
  GazeReadOptions sized;
  sized.frame_size = FrameSize{5760, 1010};
  EXPECT_GT(exercise(GazeFormat::pupil, "pupil_new.csv"), 0);
  EXPECT_GT(exercise(GazeFormat::pupil, "pupil_old.csv"), 0);
  EXPECT_GT(exercise(GazeFormat::tobii, "tobii_sdk.csv"), 0);
  EXPECT_GT(exercise(GazeFormat::tobii_tsv, "tobii_studio.tsv"), 0);
  EXPECT_GT(exercise(GazeFormat::tobii_tsv, "tobii_prolab.tsv"), 0);
  EXPECT_GT(exercise(GazeFormat::tobii_tsv, "tobii_fixations.tsv"), 0);
  EXPECT_GT(exercise(GazeFormat::dreyeve, "dreyeve_etg.txt"), 0);
  EXPECT_GT(exercise(GazeFormat::datad, "datad_feature.csv", sized), 0);
}

TEST(ImportRobustness, UdacityLogParsingNeverCrashes) {
  TempDir tmp;
  std::string good =
      "center,left,right,steering,throttle,brake,speed\n"
      "IMG/center_2016_12_01_13_30_48_287.jpg, IMG/left_2016_12_01_13_30_48_287.jpg, "
      "IMG/right_2016_12_01_13_30_48_287.jpg, 0.1, 0.5, 0, 30.1\n"
      "C:\\sim\\IMG\\center_2016_12_01_13_30_48_387.jpg,C:\\sim\\IMG\\left_2016_12_01_13_30_48_387.jpg,x.jpg,-0.25,0.5,"
      "0,29\n";
  std::mt19937 rng(777);
  for (int i = 0; i < 400; ++i) {
    const auto log = tmp / ("driving_log" + std::to_string(i) + ".csv");
    write_text(log,
               i < static_cast<int>(good.size()) ? good.substr(0, static_cast<std::size_t>(i)) : mutate(good, rng));
    UdacityOptions o;
    o.log = log;
    o.out = tmp / "out";
    try {
      import_udacity(o);  // the images are absent: every variant that parses is refused for them
      ADD_FAILURE() << "imported without images";
    } catch (const InputError&) {
    }
    std::filesystem::remove(log);
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "out"));
}

}  // namespace
