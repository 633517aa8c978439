#include <gtest/gtest.h>

#include "views/text_canvas.hpp"

using namespace gd::ui;

TEST(TextCanvas, TextIsClippedAndUtf8RoundTrips) {
  TextCanvas c(10, 2);
  c.text(0, 0, "héllo ▀ wörld");
  EXPECT_EQ(c.row(0), "héllo ▀ wö");
  EXPECT_EQ(c.text(8, 1, "abc"), 2);
  EXPECT_EQ(c.row(1), "        ab");
  c.put(-1, 0, 'x', {});  // ignored
  c.put(10, 1, 'x', {});
}

TEST(TextCanvas, BoxWithTitleAndAsciiFallback) {
  TextCanvas u(8, 3);
  u.box({0, 0, 8, 3}, {}, "ab");
  EXPECT_EQ(u.str(), "┌─ ab ─┐\n│      │\n└──────┘");
  TextCanvas a(6, 3, false);
  a.box({0, 0, 6, 3});
  a.text(1, 1, "é");
  EXPECT_EQ(a.str(), "+----+\n|?   |\n+----+");
}

TEST(TextCanvas, InvalidUtf8BecomesReplacementCharacter) {
  auto s = utf8_decode(
      "a\xff"
      "b");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[1], U'\uFFFD');
}
