#include <gtest/gtest.h>

#include "core/drive/frame_cache.hpp"

using namespace gd;

TEST(FrameCache, BoundedByBytesAndLeastRecentlyUsedGoesFirst) {
  FrameCache cache(3 * 100);  // three 10x10 8-bit images
  int loads = 0;
  auto load = [&](long k) {
    ++loads;
    return cv::Mat(10, 10, CV_8UC1, cv::Scalar(static_cast<double>(k)));
  };
  for (long k = 0; k < 3; ++k) cache.get(k, load);
  EXPECT_EQ(loads, 3);
  cache.get(0, load);  // 0 becomes most recent
  EXPECT_EQ(loads, 3);
  cache.get(3, load);  // evicts 1, the least recent
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_LE(cache.bytes(), 300u);
  cache.get(0, load);
  cache.get(2, load);
  EXPECT_EQ(loads, 4);
  cache.get(1, load);
  EXPECT_EQ(loads, 5);
  EXPECT_EQ(cache.get(1, load)->at<uchar>(0, 0), 1);
}

TEST(FrameCache, FailedLoadCachesNothing) {
  FrameCache cache(1000);
  EXPECT_THROW(cache.get(1, [](long) -> cv::Mat { throw std::runtime_error("bad"); }), std::runtime_error);
  EXPECT_EQ(cache.size(), 0u);
}
