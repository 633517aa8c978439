// parse_json, the one JSON parser of every reader: depth and duplicate keys refused, nlohmann's
// errors mapped to `file:line: field: expected ..., found ...`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/util/json_file.hpp"
#include "core/util/json_parse.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;

namespace {

std::string refusal(const std::string& text, const std::string& path = "x.json") {
  try {
    parse_json(text, path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 80);
  return "";
}

}  // namespace

TEST(JsonParse, KeepsOrdinaryDocuments) {
  const auto j = parse_json("{\"a\": [1, {\"b\": 2}], \"c\": \"\xc3\xa9\"}", "x.json");
  EXPECT_EQ(j["a"][1]["b"], 2);
  EXPECT_EQ(j["c"], "\xc3\xa9");
  // Exactly the maximum depth is fine.
  EXPECT_NO_THROW(parse_json(std::string(json_max_depth, '[') + std::string(json_max_depth, ']'), "x.json"));
}

// Nesting 10^5 deep used to overflow the stack (SIGSEGV) in every command; now it is refused with the line.
TEST(JsonParse, RefusesDeepNestingWithFileAndLine) {
  const std::string deep = "{\n\"a\": 1,\n\"extra\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_NE(refusal(deep).find("x.json:3: extra: expected JSON nested at most 32 levels deep, found deeper nesting"),
            std::string::npos)
      << refusal(deep);
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"k\":";
  objects += "1" + std::string(100000, '}');
  EXPECT_NE(refusal(objects).find("x.json:1: k.k.k"), std::string::npos);
}

TEST(JsonParse, RefusesDuplicateKeysWithBothLines) {
  const std::string text = "{\n \"frame_count\": 240,\n \"frame_count\": 99999999\n}";
  EXPECT_NE(
      refusal(text).find(
          "x.json:3: frame_count: expected each key once in an object, found 'frame_count' again (first at line 2)"),
      std::string::npos)
      << refusal(text);
  // The same key in two different objects is fine.
  EXPECT_NO_THROW(parse_json("{\"a\": {\"k\": 1}, \"b\": {\"k\": 2}}", "x.json"));
  EXPECT_NE(refusal("{\"gaze\": {\"device\": \"a\",\n \"device\": \"b\"}}")
                .find("x.json:2: gaze.device: expected each key once"),
            std::string::npos);
}

// nlohmann's own "number overflow parsing '1e400'" had no file, line or field.
TEST(JsonParse, NumberOutOfRangeNamesFileLineAndField) {
  const std::string msg = refusal("{\n  \"fps\": 10,\n  \"frame_count\": 1e400\n}", "drive.json");
  EXPECT_NE(msg.find("drive.json:3: frame_count: expected a number within the range of a double, found '1e400'"),
            std::string::npos)
      << msg;
}

TEST(JsonParse, SyntaxErrorsAndBadUtf8KeepTheMessageValidUtf8) {
  const std::string msg = refusal("{\n\"name\": \"a\xff\"}");
  EXPECT_NE(msg.find("x.json:2: expected valid JSON, found a syntax error"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\xff'), std::string::npos) << "raw byte in the message";
  EXPECT_NO_THROW(nlohmann::json(msg).dump());
}

// Lines are counted on from the previous key, not from the start for every key (that was quadratic:
// a 64 KB model header of many keys took over 100 ms). The lines stay right.
TEST(JsonParse, ManyKeysKeepTheirLines) {
  std::string text = "{\n";
  for (int i = 0; i < 20000; ++i) text += "\"k" + std::to_string(i) + "\": " + std::to_string(i) + ",\n";
  EXPECT_EQ(parse_json(text + "\"end\": 0\n}", "x.json").size(), 20001u);
  const std::string msg = refusal(text + "\"k17\": 1\n}");
  EXPECT_NE(msg.find("x.json:20002: k17: expected each key once in an object, found 'k17' again (first at line 19)"),
            std::string::npos)
      << msg;
  // A syntax error after them (its line is counted from the error's byte).
  EXPECT_NE(refusal(text + "\"z\": tru }").find("x.json:20002: expected valid JSON"), std::string::npos);
}

TEST(JsonParse, OffsetLinesAndNonThrowingForm) {
  Problems p;
  EXPECT_FALSE(parse_json("{\"a\": 1, \"a\": 2}", "labels.journal", p, 7).has_value());
  EXPECT_NE(p.str().find("labels.journal:7: a: expected each key once"), std::string::npos) << p.str();
}

// JsonFile (drive.json, labels.json, dataset.json, settings) goes through parse_json.
TEST(JsonFile, RefusesDuplicatesAndDepthAndRangeChecksIntegersBeforeNarrowing) {
  Problems p;
  EXPECT_FALSE(JsonFile::parse("{\"w\": 1,\n\"w\": 2}", "d.json", p).ok());
  EXPECT_NE(p.str().find("d.json:2: w: expected each key once"), std::string::npos) << p.str();

  Problems q;
  JsonFile f = JsonFile::parse(
      "{\"a\": 4294967297,\n\"b\": 2147483648,\n\"c\": 18446744073709551615,\n\"d\": -3, \"e\": 7}", "d.json", q);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f.integer_field("a", true, 1, 16384, -1), -1);
  EXPECT_EQ(f.integer_field("b", true, 1, 16384, -1), -1);
  EXPECT_EQ(f.integer_field("c", true, 0, 100, -1), -1);
  EXPECT_EQ(f.integer_field("d", true, 0, 100, -1), -1);
  EXPECT_EQ(f.integer_field("e", true, 0, 100, -1), 7);
  EXPECT_NE(q.str().find("d.json:1: a: expected an integer <= 16384, found 4294967297"), std::string::npos) << q.str();
  EXPECT_NE(q.str().find("d.json:2: b: expected an integer <= 16384, found 2147483648"), std::string::npos) << q.str();
  EXPECT_NE(q.str().find("d.json:3: c: expected an integer <= 100, found 18446744073709551615"), std::string::npos)
      << q.str();
  EXPECT_NE(q.str().find("d.json:4: d: expected an integer >= 0, found -3"), std::string::npos) << q.str();
}
