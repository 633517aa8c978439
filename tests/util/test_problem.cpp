#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/util/problem.hpp"

using namespace gd;

TEST(Problems, FormatsFileLineField) {
  Problem p{Severity::error, "d/frames.csv", 12, "steering", "expected a finite number, found 'nan'"};
  EXPECT_EQ(p.str(), "d/frames.csv:12: steering: expected a finite number, found 'nan'");
  Problem w{Severity::warning, "g.csv", 0, "", "odd"};
  EXPECT_EQ(w.str(), "g.csv: warning: odd");
}

TEST(Problems, CapsRepeatsOfOneKindButCountsThem) {
  Problems ps(3);
  for (int i = 0; i < 10; ++i) ps.error("f.csv", i + 1, "t", "expected a number, found 'x" + std::to_string(i) + "'");
  ps.warning("f.csv", 99, "x", "other");
  EXPECT_EQ(ps.error_count(), 10u);
  EXPECT_EQ(ps.warning_count(), 1u);
  auto lines = ps.lines();
  ASSERT_EQ(lines.size(), 5u);  // 3 stored errors, 1 warning, 1 summary
  EXPECT_NE(lines.back().find("7 more errors"), std::string::npos);
}

// A problem message that quotes raw bytes stays valid UTF-8, so a JSON dump of it never throws.
TEST(Problems, MessagesWithInvalidUtf8AreEscaped) {
  Problems p;
  p.error("f.csv", 2, "x\xff", "expected a number, found 'a\xff\xc3\xa9'");
  EXPECT_EQ(p.items()[0].message, "expected a number, found 'a\\xff\xc3\xa9'");
  EXPECT_EQ(p.items()[0].field, "x\\xff");
  EXPECT_NO_THROW(nlohmann::json(p.str()).dump());
}
