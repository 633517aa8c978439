#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/util/csv.hpp"

using namespace gd;

TEST(Csv, SplitsFieldsAndNumbersLines) {
  auto f = CsvFile::parse("a,b,c\n1, 2 ,3\n\n4,5,6\n", "x.csv");
  ASSERT_EQ(f.rows().size(), 3u);
  EXPECT_EQ(f.rows()[1].line, 2);
  EXPECT_EQ(f.rows()[1].fields[1], "2");
  EXPECT_EQ(f.rows()[2].line, 4);  // blank line skipped, numbering kept
  EXPECT_FALSE(f.last_line_unterminated());
}

TEST(Csv, HandlesCrLfAndDoubleCrAndBom) {
  auto f = CsvFile::parse("\xEF\xBB\xBFh1;h2\r\r\nx;(1, 2)\r\ny;z", "t.csv", {';'});
  ASSERT_EQ(f.rows().size(), 3u);
  EXPECT_EQ(f.rows()[0].fields[0], "h1");
  EXPECT_EQ(f.rows()[1].fields[1], "(1, 2)");
  EXPECT_EQ(f.rows()[2].fields[1], "z");
  EXPECT_TRUE(f.last_line_unterminated());
}

TEST(Csv, QuotedFieldsAndSpaceSeparated) {
  auto f = CsvFile::parse("\"a,b\",\"say \"\"hi\"\"\",c\n", "q.csv");
  ASSERT_EQ(f.rows()[0].fields.size(), 3u);
  EXPECT_EQ(f.rows()[0].fields[0], "a,b");
  EXPECT_EQ(f.rows()[0].fields[1], "say \"hi\"");
  auto g = CsvFile::parse("1  2 3\n", "s.txt", {' ', true, true});
  ASSERT_EQ(g.rows()[0].fields.size(), 3u);
  EXPECT_EQ(g.rows()[0].fields[2], "3");
}

TEST(Csv, StrictNumbers) {
  EXPECT_EQ(parse_double("1.5"), 1.5);
  EXPECT_EQ(parse_double("+2"), 2.0);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_TRUE(std::isnan(*parse_double("nan")));
  EXPECT_EQ(parse_int("42"), 42);
  EXPECT_FALSE(parse_int("4.2"));
  EXPECT_EQ(describe_field(""), "empty");
  EXPECT_EQ(describe_field("abc"), "'abc'");
}

// A file of 15 bytes or less is held inline by std::string (small-string optimisation): moving the
// CsvFile used to move those bytes and leave every field view pointing into the moved-from object.
TEST(Csv, FieldViewsSurviveMovesOfShortFiles) {
  CsvFile a = CsvFile::parse("t,x,y,valid\n", "gaze.csv");
  CsvFile b = std::move(a);
  std::optional<CsvFile> c;
  c.emplace(std::move(b));
  CsvFile d = CsvFile::parse("q\n", "other.csv");
  d = std::move(*c);
  c.reset();
  ASSERT_EQ(d.rows().size(), 1u);
  ASSERT_EQ(d.rows()[0].fields.size(), 4u);
  EXPECT_EQ(d.rows()[0].fields[0], "t");
  EXPECT_EQ(d.rows()[0].fields[3], "valid");
}

// Messages quote file bytes: non-UTF-8 and control bytes are escaped so that the text stays valid
// UTF-8 (info --json dumps it) and printable.
TEST(Csv, DescribeFieldEscapesBytesThatAreNotUtf8) {
  EXPECT_EQ(describe_field("a\xff"
                           "b"),
            "'a\\xffb'");
  EXPECT_EQ(describe_field("\xc3\xa9t\xc3"), "'\xc3\xa9t\\xc3'");  // a cut UTF-8 sequence at the end
  EXPECT_EQ(describe_field("a\tb"), "'a\\x09b'");
  EXPECT_NO_THROW(nlohmann::json(describe_field("\xfe\xff")).dump());
}
