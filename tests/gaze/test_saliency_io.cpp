// Reading gaze-map images (8/16-bit, gray/colour, truncated) and fixation-point CSVs (with or without
// a header, gaze.csv-style, bad fields with file, line and field).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/gaze/saliency_io.hpp"
#include "core/util/problem.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.problems().str();
  }
  return "no error";
}

TEST(SaliencyIo, ReadsEightAndSixteenBitGrayAndColour) {
  test::TempDir tmp;
  cv::Mat g8 = (cv::Mat_<uint8_t>(2, 3) << 0, 10, 20, 30, 40, 255);
  cv::Mat g16;
  g8.convertTo(g16, CV_16U, 257);
  cv::Mat bgr;
  cv::cvtColor(g8, bgr, cv::COLOR_GRAY2BGR);
  cv::imwrite((tmp / "g8.png").string(), g8);
  cv::imwrite((tmp / "g16.png").string(), g16);
  cv::imwrite((tmp / "bgr.png").string(), bgr);
  cv::Mat a = read_saliency_map_image(tmp / "g8.png"), b = read_saliency_map_image(tmp / "g16.png"),
          c = read_saliency_map_image(tmp / "bgr.png");
  ASSERT_EQ(a.type(), CV_64F);
  EXPECT_EQ(a.size(), cv::Size(3, 2));
  EXPECT_EQ(a.at<double>(1, 2), 255.0);
  EXPECT_EQ(b.at<double>(1, 2), 65535.0);  // raw values: the metrics are scale invariant
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(SaliencyIo, RefusesMissingTruncatedAndNonImages) {
  test::TempDir tmp;
  cv::Mat g(20, 40, CV_8UC1);
  cv::randu(g, 0, 255);
  cv::imwrite((tmp / "ok.png").string(), g);
  std::string bytes = test::read_text(tmp / "ok.png");
  test::write_text(tmp / "cut.png", bytes.substr(0, bytes.size() / 2));
  test::write_text(tmp / "text.png", "hello");
  test::write_text(tmp / "empty.png", "");
  EXPECT_NE(error_of([&] {
              read_saliency_map_image(tmp / "cut.png");
            }).find("cut.png: expected an 8- or 16-bit PNG, found a truncated PNG"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_saliency_map_image(tmp / "text.png"); }).find("cannot be decoded"), std::string::npos);
  EXPECT_NE(error_of([&] { read_saliency_map_image(tmp / "empty.png"); }).find("empty file"), std::string::npos);
  EXPECT_NE(error_of([&] { read_saliency_map_image(tmp / "none.png"); }).find("none.png"), std::string::npos);
}

TEST(SaliencyIo, PointsWithAndWithoutHeader) {
  test::TempDir tmp;
  test::write_text(tmp / "plain.csv", "0.1,0.2\r\n\r\n0.3,0.4\r\n");
  test::write_text(tmp / "header.csv", "x,y\n0.5,0.6\n");
  test::write_text(tmp / "gaze.csv", "t,x,y,valid\n0,0.1,0.1,1\n0.1,nan,nan,0\n0.2,0.9,1,1\n");
  auto a = read_fixation_points_csv(tmp / "plain.csv");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].x, 0.3);
  EXPECT_EQ(a[1].y, 0.4);
  EXPECT_EQ(read_fixation_points_csv(tmp / "header.csv")[0].y, 0.6);
  auto g = read_fixation_points_csv(tmp / "gaze.csv");  // the invalid sample is skipped
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[1].x, 0.9);
}

TEST(SaliencyIo, BadPointsNameFileLineAndField) {
  test::TempDir tmp;
  test::write_text(tmp / "bad.csv", "x,y\n0.5,0.5\n0.5,abc\n320,0.5\n0.2\n0.1,NaN\n");
  const std::string e = error_of([&] { read_fixation_points_csv(tmp / "bad.csv"); });
  EXPECT_NE(e.find("bad.csv:3: y: expected a normalised coordinate in [0,1], found 'abc'"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.csv:4: x: expected a normalised coordinate in [0,1]"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.csv:5: expected 2 fields"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.csv:6: y:"), std::string::npos) << e;
  test::write_text(tmp / "noxy.csv", "a,b\n0.1,0.2\n");
  EXPECT_NE(error_of([&] {
              read_fixation_points_csv(tmp / "noxy.csv");
            }).find("noxy.csv:1: header: expected columns named 'x' and 'y'"),
            std::string::npos);
  test::write_text(tmp / "empty.csv", "");
  EXPECT_NE(error_of([&] { read_fixation_points_csv(tmp / "empty.csv"); }).find("empty file"), std::string::npos);
  test::write_text(tmp / "header_only.csv", "x,y\n");
  EXPECT_NE(error_of([&] { read_fixation_points_csv(tmp / "header_only.csv"); }).find("at least one fixation point"),
            std::string::npos);
}

}  // namespace
