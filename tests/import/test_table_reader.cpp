// TableReader streams the same rows as CsvFile (the foundation's whole-file reader, an independent
// implementation): line numbers, line ends, BOM, blank lines, quotes, trimming; plus last() and lines
// longer than its buffer.
#include "core/import/table_reader.hpp"
#include "tests/import/import_test_support.hpp"

using namespace gd;
using namespace gd::test;

namespace {

struct Rows {
  std::vector<long> lines;
  std::vector<std::vector<std::string>> fields;
  std::vector<bool> last;
};

Rows stream(const std::string& path, TableOptions o) {
  Rows r;
  TableReader in(path, o);
  while (in.next()) {
    r.lines.push_back(in.row().line);
    r.fields.emplace_back(in.row().fields.begin(), in.row().fields.end());
    r.last.push_back(in.last());
  }
  return r;
}

Rows whole(const std::string& path, CsvOptions o) {
  Rows r;
  CsvFile f = CsvFile::read(path, o);
  for (std::size_t i = 0; i < f.rows().size(); ++i) {
    r.lines.push_back(f.rows()[i].line);
    r.fields.emplace_back(f.rows()[i].fields.begin(), f.rows()[i].fields.end());
    r.last.push_back(i + 1 == f.rows().size());
  }
  return r;
}

TEST(TableReader, SameRowsAsCsvFile) {
  TempDir tmp;
  const std::vector<std::string> cases = {
      "a,b,c\n1,2,3\n",
      "\xef\xbb\xbf"
      "a, b ,c\r\n\r\n1,\"x,y\",3\r\n",
      "h1;h2\r\r\n(0.1, 0.2);5\r\r\n\r\r\n(nan, nan);6",  // the Tobii 4C line ends, a last line without newline
      "a,\"say \"\"hi\"\"\",c\n,,\n   \n last , row ,\n",
      "",
      "\n\n\n",
      "only\n",
  };
  for (char delim : {',', ';'}) {
    for (const auto& text : cases) {
      std::string path = write_variant(tmp, "t.csv", text);
      TableOptions to;
      to.delimiter = delim;
      CsvOptions co;
      co.delimiter = delim;
      Rows a = stream(path, to), b = whole(path, co);
      EXPECT_EQ(a.lines, b.lines) << text;
      EXPECT_EQ(a.fields, b.fields) << text;
      EXPECT_EQ(a.last, b.last) << text;
    }
  }
}

TEST(TableReader, TabsAreKeptInFieldsOfATabSeparatedFile) {
  TempDir tmp;
  std::string path = write_variant(tmp, "t.tsv", "A\tB C\t\n 1\t2 \t3\n");
  TableOptions to;
  to.delimiter = '\t';
  CsvOptions co;
  co.delimiter = '\t';
  Rows a = stream(path, to), b = whole(path, co);
  EXPECT_EQ(a.fields, b.fields);
  ASSERT_EQ(a.fields.size(), 2u);
  EXPECT_EQ(a.fields[1][0], " 1");  // not trimmed: spaces may be data when tabs delimit
}

TEST(TableReader, WhitespaceRunsDelimit) {
  TempDir tmp;
  std::string path = write_variant(tmp, "etg.txt", "frame_etg frame_gar  X\tY\n  0 0\t\t313.81 256.40 \n");
  TableOptions o;
  o.whitespace = true;
  Rows a = stream(path, o);
  ASSERT_EQ(a.fields.size(), 2u);
  EXPECT_EQ(a.fields[0], (std::vector<std::string>{"frame_etg", "frame_gar", "X", "Y"}));
  EXPECT_EQ(a.fields[1], (std::vector<std::string>{"0", "0", "313.81", "256.40"}));
}

TEST(TableReader, LinesLongerThanTheBufferAndManyRows) {
  TempDir tmp;
  std::string longline(3u << 20, 'x');  // 3 MiB: longer than the 1 MiB buffer
  std::string text = "h\n" + longline + ",end\n";
  for (int i = 0; i < 200000; ++i) text += std::to_string(i) + ",v\n";
  std::string path = write_variant(tmp, "big.csv", text);
  TableReader in(path);
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.row().fields[0], "h");
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.row().fields[0].size(), longline.size());
  EXPECT_EQ(in.row().fields[1], "end");
  long n = 0, last_line = 0;
  while (in.next()) {
    EXPECT_EQ(in.row().fields[0], std::to_string(n));
    last_line = in.row().line;
    ++n;
  }
  EXPECT_EQ(n, 200000);
  EXPECT_EQ(last_line, 200002);
}

TEST(TableReader, MissingFileAndFolderAreInputErrors) {
  TempDir tmp;
  std::string m = refusal([&] { TableReader in((tmp / "none.csv").string()); });
  EXPECT_NE(m.find("none.csv: file not found"), std::string::npos) << m;
  m = refusal([&] { TableReader in(tmp.path().string()); });
  EXPECT_NE(m.find("expected a file, found a folder"), std::string::npos) << m;
}

}  // namespace
