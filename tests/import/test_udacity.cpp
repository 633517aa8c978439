// `import udacity` on logs written by the tests (with small JPEG/PNG frames): header or none, "," or
// ", ", relative or Windows paths, missing images, timestamps from the names, unit conversions, and
// every refusal writing nothing.
#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/image_header.hpp"
#include "core/import/udacity.hpp"
#include "tests/import/import_test_support.hpp"

using namespace gd;
using namespace gd::test;
namespace fs = std::filesystem;

namespace {

const char* kStamps[] = {"2016_12_01_13_30_48_287", "2016_12_01_13_30_48_387", "2016_12_01_13_30_48_490",
                         "2016_12_01_13_30_48_590"};

cv::Mat picture(int i, int w = 32, int h = 16) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(40 * i, 100, 200 - 40 * i));
  return m;
}

// A recording folder: IMG/center_<stamp>.jpg for each stamp (only the centre camera's images).
struct Recording {
  TempDir tmp;
  fs::path dir() const { return tmp / "rec"; }
  fs::path log() const { return dir() / "driving_log.csv"; }
  explicit Recording(const char* ext = "jpg", int n = 4) {
    fs::create_directories(dir() / "IMG");
    for (int i = 0; i < n; ++i)
      cv::imwrite((dir() / "IMG" / (std::string("center_") + kStamps[i] + "." + ext)).string(), picture(i));
  }
  // Rows "IMG/center_S.jpg, IMG/left_S.jpg, IMG/right_S.jpg, steering, throttle, brake, speed".
  void write_log(const std::string& sep, bool header, const std::vector<std::pair<double, double>>& steer_speed,
                 const std::string& prefix = "IMG/", const std::string& ext = "jpg") const {
    std::string s = header ? "center,left,right,steering,throttle,brake,speed\n" : "";
    for (std::size_t i = 0; i < steer_speed.size(); ++i) {
      std::string stamp = kStamps[i];
      s += prefix + "center_" + stamp + "." + ext + sep + prefix + "left_" + stamp + "." + ext + sep + prefix +
           "right_" + stamp + "." + ext + sep + shortest_of(steer_speed[i].first) + sep + "0.5" + sep + "0" + sep +
           shortest_of(steer_speed[i].second) + "\n";
    }
    write_text(log(), s);
  }
  static std::string shortest_of(double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  }
};

const std::vector<std::pair<double, double>> kRows = {{0, 30.18667}, {0.25, 30.0}, {-0.5, 20.5}, {1, 0}};

UdacityOptions opts(const Recording& r, const std::string& out = "drive") {
  UdacityOptions o;
  o.log = r.log();
  o.out = r.tmp / out;
  return o;
}

TEST(UdacityImport, HeaderCommaSpaceRelativePaths) {
  Recording r;
  r.write_log(", ", true, kRows);
  ImportReport rep = import_udacity(opts(r));
  EXPECT_EQ(rep.rows_read, 4);
  EXPECT_EQ(rep.written, 4);
  EXPECT_EQ(rep.rejected.total(), 0);
  Problems p;
  Drive d = Drive::open(r.tmp / "drive", p);
  EXPECT_TRUE(p.empty()) << p.str();
  const DriveMeta& m = d.meta();
  EXPECT_EQ(m.frames, FrameKind::jpg);
  EXPECT_EQ(m.width, 32);
  EXPECT_EQ(m.height, 16);
  EXPECT_EQ(m.name, "drive");
  EXPECT_EQ(m.track, "udacity");
  EXPECT_DOUBLE_EQ(m.fps, 10.0);  // steps 0.100, 0.103, 0.100 s: the median is 0.1 s
  ASSERT_EQ(d.frame_count(), 4);
  const auto& f = d.frames();
  EXPECT_DOUBLE_EQ(f[0].t, 0.0);
  EXPECT_DOUBLE_EQ(f[1].t, 0.1);
  EXPECT_DOUBLE_EQ(f[2].t, 0.203);
  EXPECT_DOUBLE_EQ(f[3].t, 0.303);
  EXPECT_DOUBLE_EQ(f[1].steering, 6.25);  // 0.25 * 25 deg, positive = right as in the simulator
  EXPECT_DOUBLE_EQ(f[2].steering, -12.5);
  EXPECT_DOUBLE_EQ(f[3].steering, 25.0);
  EXPECT_DOUBLE_EQ(f[0].speed, 30.18667 * 0.44704);
  EXPECT_DOUBLE_EQ(f[3].speed, 0.0);
  EXPECT_FALSE(d.has_recovery_column());
  EXPECT_EQ(read_text(d.frame_path(2)), read_text(r.dir() / "IMG" / (std::string("center_") + kStamps[2] + ".jpg")));
  EXPECT_EQ(d.image(3)->cols, 32);
  EXPECT_EQ(m.extra["import"]["camera"], "center");
}

TEST(UdacityImport, NoHeaderCommaWindowsAbsolutePathsAndCrlf) {
  Recording r;
  r.write_log(",", false, kRows, "C:\\Users\\driver\\Desktop\\data\\IMG\\");
  std::string text = replace_all(read_text(r.log()), "\n", "\r\n");
  write_text(r.log(), text);
  ImportReport rep = import_udacity(opts(r));
  EXPECT_EQ(rep.rows_read, 4);
  EXPECT_EQ(rep.written, 4);
  std::string all;
  for (const auto& c : rep.conversions) all += c + "\n";
  EXPECT_TRUE(contains(all, "no header: columns by position")) << all;
  EXPECT_TRUE(contains(all, "paths: 4 found as <logdir>/IMG/<basename>")) << all;
  Problems p;
  Drive d = Drive::open(r.tmp / "drive", p);
  EXPECT_DOUBLE_EQ(d.frames()[2].t, 0.203);
  EXPECT_DOUBLE_EQ(d.frames()[1].steering, 6.25);
}

TEST(UdacityImport, PosixAbsolutePathsAndPngFrames) {
  Recording r("png");
  r.write_log(",", true, kRows, (r.dir() / "IMG").string() + "/", "png");
  ImportReport rep = import_udacity(opts(r));
  Problems p;
  Drive d = Drive::open(r.tmp / "drive", p);
  EXPECT_EQ(d.meta().frames, FrameKind::png);
  EXPECT_EQ(d.frame_count(), 4);
  EXPECT_EQ(d.image(0)->rows, 16);
}

TEST(UdacityImport, MissingImagesRefusedWithCountAndFirstNamesUnlessSkipped) {
  Recording r;
  r.write_log(", ", true, kRows);
  fs::remove(r.dir() / "IMG" / (std::string("center_") + kStamps[1] + ".jpg"));
  fs::remove(r.dir() / "IMG" / (std::string("center_") + kStamps[3] + ".jpg"));
  std::string m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(
      contains(m,
               "center: expected every center image, found 2 of 4 missing: IMG/center_2016_12_01_13_30_48_387.jpg, "
               "IMG/center_2016_12_01_13_30_48_590.jpg"))
      << m;
  EXPECT_TRUE(contains(m, "--skip-missing")) << m;
  EXPECT_FALSE(fs::exists(r.tmp / "drive"));  // nothing written
  UdacityOptions o = opts(r);
  o.skip_missing = true;
  ImportReport rep = import_udacity(o);
  EXPECT_EQ(rep.written, 2);
  EXPECT_EQ(rep.rejected.count("image missing"), 2);
  EXPECT_EQ(rep.rejected.items()[0].first_lines, (std::vector<long>{3, 5}));
  Problems p;
  Drive d = Drive::open(r.tmp / "drive", p);
  EXPECT_EQ(d.frame_count(), 2);
  EXPECT_DOUBLE_EQ(d.frames()[1].t, 0.203);  // the kept rows keep their own times
  // Only the chosen camera is needed: the left images were never there.
  o = opts(r, "left");
  o.camera = "left";
  m = refusal([&] { import_udacity(o); });
  EXPECT_TRUE(
      contains(m, "left: expected every left image, found 4 of 4 missing: IMG/left_2016_12_01_13_30_48_287.jpg"))
      << m;
}

TEST(UdacityImport, SteeringScaleIsASetting) {
  Recording r;
  r.write_log(", ", true, kRows);
  UdacityOptions o = opts(r);
  o.steering_scale_deg = 10;
  import_udacity(o);
  Problems p;
  EXPECT_DOUBLE_EQ(Drive::open(r.tmp / "drive", p).frames()[2].steering, -5.0);
}

TEST(UdacityImport, NamesWithoutIncreasingTimesFallBackToTheStatedRate) {
  Recording r;
  r.write_log(", ", true, kRows);
  // Swap two rows: the names' times then go back.
  std::string text = read_text(r.log());
  auto l2 = text.find("IMG/center_2016_12_01_13_30_48_387");
  auto l3 = text.find("IMG/center_2016_12_01_13_30_48_490");
  auto l4 = text.find("IMG/center_2016_12_01_13_30_48_590");
  std::string swapped = text.substr(0, l2) + text.substr(l3, l4 - l3) + text.substr(l2, l3 - l2) + text.substr(l4);
  write_text(r.log(), swapped);
  UdacityOptions o = opts(r);
  o.fallback_fps = 8;
  ImportReport rep = import_udacity(o);
  ASSERT_EQ(rep.notes.size(), 1u);
  EXPECT_TRUE(contains(rep.notes[0], "the names' times do not increase at line 4")) << rep.notes[0];
  EXPECT_TRUE(contains(rep.notes[0], "t = row / 8 fps (--fps)")) << rep.notes[0];
  Problems p;
  Drive d = Drive::open(r.tmp / "drive", p);
  EXPECT_DOUBLE_EQ(d.meta().fps, 8.0);
  EXPECT_DOUBLE_EQ(d.frames()[3].t, 3.0 / 8);
  // A name without a timestamp falls back too.
  fs::rename(r.dir() / "IMG" / (std::string("center_") + kStamps[0] + ".jpg"), r.dir() / "IMG" / "first.jpg");
  write_text(r.log(), replace_all(text, std::string("IMG/center_") + kStamps[0] + ".jpg", "IMG/first.jpg"));
  o.force = true;
  rep = import_udacity(o);
  EXPECT_TRUE(contains(rep.notes[0], "'first.jpg' (line 2) has no timestamp in its name")) << rep.notes[0];
}

TEST(UdacityImport, BadLogsAreRefusedWithLineAndField) {
  Recording r;
  auto refuse = [&](const std::string& text) {
    write_text(r.log(), text);
    std::string m = refusal([&] { import_udacity(opts(r)); });
    EXPECT_FALSE(fs::exists(r.tmp / "drive")) << m;
    return m;
  };
  r.write_log(", ", true, kRows);
  const std::string good = read_text(r.log());
  std::string m = refuse(replace_all(good, ", 0.25, ", ", 1.5, "));
  EXPECT_TRUE(contains(
      m, "driving_log.csv:3: steering: expected a value in [-1,1] (the simulator's normalised steering), found '1.5'"))
      << m;
  m = refuse(replace_all(good, ", 0.25, ", ", nan, "));
  EXPECT_TRUE(contains(m, "driving_log.csv:3: steering: expected a finite number in [-1,1], found 'nan'")) << m;
  m = refuse(replace_all(good, "20.5\n", "-3\n"));
  EXPECT_TRUE(contains(m, "driving_log.csv:4: speed: expected a speed >= 0 in mph, found '-3'")) << m;
  m = refuse(replace_all(good, ",speed\n", "\n"));
  EXPECT_TRUE(contains(m,
                       "driving_log.csv:1: header: expected a header 'center,left,right,steering,throttle,brake,speed' "
                       "(or none) (missing: speed)"))
      << m;
  m = refuse(replace_all(replace_all(good, ", ", ";"), ",", ";"));
  EXPECT_TRUE(contains(m, "separated by ';'")) << m;
  m = refuse(replace_all(good.substr(good.find('\n') + 1), ", ", ";"));
  EXPECT_TRUE(contains(m,
                       "driving_log.csv:1: expected 7 fields (center,left,right,steering,throttle,brake,speed) "
                       "separated by ',' or ', ', found 1; the fields seem separated by ';'"))
      << m;
  m = refuse("");
  EXPECT_TRUE(contains(m, "found an empty file")) << m;
  m = refuse("center,left,right,steering,throttle,brake,speed\n");
  EXPECT_TRUE(contains(m, "expected at least one data row, found only the header")) << m;
  m = refuse(fixture_text("pupil_new.csv"));
  EXPECT_TRUE(contains(m, "this looks like a Pupil Player gaze_positions.csv")) << m;
  m = refuse(replace_all(good, "IMG/center_2016_12_01_13_30_48_387.jpg", ""));
  EXPECT_TRUE(contains(m, "driving_log.csv:3: center: expected the path of the center image, found empty")) << m;
}

TEST(UdacityImport, TruncatedLastRowIsSkipped) {
  Recording r;
  r.write_log(", ", true, kRows);
  std::string text = read_text(r.log());
  text = text.substr(0, text.rfind("IMG/center_2016_12_01_13_30_48_590")) +
         "IMG/center_2016_12_01_13_30_48_590.jpg, IMG/le";
  write_text(r.log(), text);
  ImportReport rep = import_udacity(opts(r));
  EXPECT_EQ(rep.written, 3);
  EXPECT_EQ(rep.rejected.count("truncated last row"), 1);
  EXPECT_EQ(rep.rejected.items()[0].first_lines, std::vector<long>{5});
}

TEST(UdacityImport, ImagesOfAnotherSizeOrUnreadableAreRefused) {
  Recording r;
  r.write_log(", ", true, kRows);
  const fs::path third = r.dir() / "IMG" / (std::string("center_") + kStamps[2] + ".jpg");
  cv::imwrite(third.string(), picture(2, 64, 16));
  std::string m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(
      contains(m,
               "expected every image 32x16 jpg like the first (IMG/center_2016_12_01_13_30_48_287.jpg), found 1 that "
               "differ: IMG/center_2016_12_01_13_30_48_490.jpg (64x16 jpg, line 4)"))
      << m;
  write_text(third, "not an image");
  m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(contains(m, "found 1 unreadable: IMG/center_2016_12_01_13_30_48_490.jpg (is neither a JPEG nor a PNG)"))
      << m;
  UdacityOptions o = opts(r);
  o.skip_missing = true;
  ImportReport rep = import_udacity(o);
  EXPECT_EQ(rep.written, 3);
  EXPECT_EQ(rep.rejected.count("image unreadable"), 1);
}

TEST(UdacityImport, NonEmptyOutRefusedWithoutForce) {
  Recording r;
  r.write_log(", ", true, kRows);
  fs::create_directories(r.tmp / "drive");
  write_text(r.tmp / "drive" / "notes.txt", "mine");
  std::string m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(contains(m, "the folder is not empty (use --force")) << m;
  UdacityOptions o = opts(r);
  o.force = true;
  import_udacity(o);
  EXPECT_EQ(read_text(r.tmp / "drive" / "notes.txt"), "mine");  // --force replaces the drive's files only
  Problems p;
  EXPECT_EQ(Drive::open(r.tmp / "drive", p).frame_count(), 4);
  // Labels are the user's work: even --force does not delete them.
  write_text(r.tmp / "drive" / "labels.json", R"({"format": "gazedrop-labels/1", "generation": 1, "segments": []})");
  std::string m2 = refusal([&] { import_udacity(o); });
  EXPECT_TRUE(contains(m2, "labels.json: the folder holds a drive with labels, which --force would delete")) << m2;
  EXPECT_TRUE(fs::exists(r.tmp / "drive" / "labels.json"));
}

TEST(UdacityNames, TimestampsAndPaths) {
  // 2016-12-01 13:30:48 UTC is 1480599048 s after 1970 (date -u -d '2016-12-01 13:30:48' +%s).
  EXPECT_EQ(udacity_name_time_ms("center_2016_12_01_13_30_48_287.jpg"), 1480599048287LL);
  EXPECT_EQ(udacity_name_time_ms("C:\\data\\IMG\\left_2016_12_01_13_30_48_287.jpg"), 1480599048287LL);
  EXPECT_EQ(udacity_name_time_ms("IMG/center_2017_01_01_00_00_00_000.jpg"), 1483228800000LL);
  EXPECT_EQ(udacity_name_time_ms("center_2000_02_29_12_00_00_001.png"), 951825600001LL);  // a leap day
  EXPECT_EQ(*udacity_name_time_ms("center_2017_01_01_00_00_00_050.jpg") -
                *udacity_name_time_ms("center_2016_12_31_23_59_59_950.jpg"),
            100);
  EXPECT_FALSE(udacity_name_time_ms("center.jpg"));
  EXPECT_FALSE(udacity_name_time_ms("center_2016_13_01_13_30_48_287.jpg"));
  EXPECT_FALSE(udacity_name_time_ms("center_2016_12_01_13_30_48_-87.jpg"));
  TempDir tmp;
  fs::create_directories(tmp / "IMG");
  write_text(tmp / "IMG" / "c.jpg", "x");
  bool fb = true;
  EXPECT_EQ(resolve_udacity_path("IMG/c.jpg", tmp.path(), fb), tmp / "IMG/c.jpg");
  EXPECT_FALSE(fb);
  EXPECT_EQ(resolve_udacity_path("IMG\\c.jpg", tmp.path(), fb), tmp / "IMG/c.jpg");
  EXPECT_EQ(resolve_udacity_path("D:\\sim\\IMG\\c.jpg", tmp.path(), fb), tmp / "IMG" / "c.jpg");
  EXPECT_TRUE(fb);
  EXPECT_EQ(resolve_udacity_path("/home/someone/else/IMG/c.jpg", tmp.path(), fb), tmp / "IMG" / "c.jpg");
  EXPECT_TRUE(fb);
}

TEST(ImageHeader, SizesFromJpegAndPngHeaders) {
  TempDir tmp;
  cv::imwrite((tmp / "a.jpg").string(), picture(1, 320, 160));
  cv::imwrite((tmp / "a.png").string(), cv::Mat(7, 9, CV_8UC1, cv::Scalar(3)));
  auto j = read_image_header(tmp / "a.jpg");
  ASSERT_TRUE(j);
  EXPECT_EQ(j->kind, FrameKind::jpg);
  EXPECT_EQ(j->width, 320);
  EXPECT_EQ(j->height, 160);
  auto p = read_image_header(tmp / "a.png");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, FrameKind::png);
  EXPECT_EQ(p->width, 9);
  EXPECT_EQ(p->height, 7);
  std::string why;
  std::string jpg = read_text(tmp / "a.jpg");
  write_text(tmp / "cut.jpg", jpg.substr(0, 30));
  EXPECT_FALSE(read_image_header(tmp / "cut.jpg", &why));
  EXPECT_EQ(why, "the JPEG header is cut short");
  write_text(tmp / "empty.jpg", "");
  EXPECT_FALSE(read_image_header(tmp / "empty.jpg", &why));
  EXPECT_EQ(why, "is empty");
  EXPECT_FALSE(read_image_header(tmp / "none.jpg", &why));
  EXPECT_EQ(why, "cannot be opened");
}

}  // namespace

// A log row naming a FIFO blocked the import forever (the image header was read with an ifstream);
// a FIFO as the log itself blocked the table reader. Both are refused at once.
TEST(UdacityImport, FifosAreRefusedWithoutBlocking) {
  Recording r;
  r.write_log(", ", true, kRows);
  const fs::path img = r.dir() / "IMG" / (std::string("center_") + kStamps[2] + ".jpg");
  fs::remove(img);
  ASSERT_EQ(::mkfifo(img.c_str(), 0644), 0);
  std::string why;
  EXPECT_FALSE(read_image_header(img, &why));
  EXPECT_EQ(why, "is not a regular file");
  std::string m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(contains(m, "found 1 unreadable: IMG/center_2016_12_01_13_30_48_490.jpg (is not a regular file)")) << m;
  fs::remove(r.log());
  ASSERT_EQ(::mkfifo(r.log().c_str(), 0644), 0);
  m = refusal([&] { import_udacity(opts(r)); });
  EXPECT_TRUE(contains(m, "driving_log.csv: expected a regular file, found a FIFO, device or socket")) << m;
}
