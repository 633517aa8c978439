#include "core/gaze/saliency_io.hpp"

#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>

#include "core/util/csv.hpp"
#include "core/util/fs.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace {

// A PNG's chunk sequence must reach IEND inside the file. Checking it first gives a precise message for a
// truncated file (the common corruption) instead of libpng's own line on stderr. Empty when fine.
std::string png_truncation(const std::string& b) {
  static const char sig[] = "\x89PNG\r\n\x1a\n";
  if (b.size() < 8 || b.compare(0, 8, sig, 8) != 0) return {};  // not a PNG: let the decoder judge it
  std::size_t pos = 8;
  while (pos + 8 <= b.size()) {
    const auto byte = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(b[i])); };
    const std::uint64_t length = (byte(pos) << 24) | (byte(pos + 1) << 16) | (byte(pos + 2) << 8) | byte(pos + 3);
    const std::string type = b.substr(pos + 4, 4);
    if (12 + length > b.size() - pos)  // pos + 8 <= size: no wrap-around
      return "a truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) + " needs " +
             std::to_string(12 + length) + " bytes, the file has " + std::to_string(b.size() - pos) + " left";
    if (type == "IEND") return {};
    pos += 12 + length;
  }
  return "a truncated PNG: it ends after " + std::to_string(b.size()) + " bytes without an IEND chunk";
}

}  // namespace

cv::Mat read_saliency_map_image(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);  // InputError when missing or unreadable
  if (bytes.empty()) throw InputError(path.string(), 0, "", "expected an 8- or 16-bit PNG, found an empty file");
  if (std::string t = png_truncation(bytes); !t.empty())
    throw InputError(path.string(), 0, "", "expected an 8- or 16-bit PNG, found " + t);
  cv::Mat raw = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                             cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.empty())
    throw InputError(
        path.string(), 0, "",
        "expected an 8- or 16-bit PNG, found data that cannot be decoded (truncated, corrupt or not an image)");
  cv::Mat out;
  raw.convertTo(out, CV_64F);
  return out;
}

namespace {

struct Columns {
  std::size_t x = 0, y = 1, count = 2;
  std::optional<std::size_t> valid;
  bool header = false;
};

std::optional<double> coordinate(const CsvFile& csv, const CsvRow& row, std::size_t col, const char* name,
                                 Problems& p) {
  if (col >= row.fields.size()) {
    p.error(csv.path(), row.line, name, "expected a normalised coordinate in [0,1], found no field");
    return std::nullopt;
  }
  auto v = parse_double(row.fields[col]);
  if (!v || !std::isfinite(*v)) {
    p.error(csv.path(), row.line, name,
            "expected a normalised coordinate in [0,1], found " + describe_field(row.fields[col]));
    return std::nullopt;
  }
  if (*v < 0 || *v > 1) {
    p.error(csv.path(), row.line, name,
            "expected a normalised coordinate in [0,1] (origin top-left), found " + describe_field(row.fields[col]) +
                " (pixel coordinates? divide by the map's width or height)");
    return std::nullopt;
  }
  return v;
}

}  // namespace

std::vector<NormalisedPoint> read_fixation_points_csv(const std::filesystem::path& path) {
  const CsvFile csv = CsvFile::read(path);
  const auto& rows = csv.rows();
  Problems p;
  if (rows.empty())
    throw InputError(csv.path(), 0, "",
                     "expected fixation points 'x,y' (normalised, origin top-left), found an empty file");
  Columns cols;
  std::size_t first = 0;
  if (!rows[0].fields.empty() && !parse_double(rows[0].fields[0])) {
    cols.header = true;
    first = 1;
    std::optional<std::size_t> x, y;
    for (std::size_t i = 0; i < rows[0].fields.size(); ++i) {
      const auto f = rows[0].fields[i];
      if (f == "x")
        x = i;
      else if (f == "y")
        y = i;
      else if (f == "valid")
        cols.valid = i;
    }
    if (!x || !y) {
      std::string found;
      for (auto f : rows[0].fields) found += (found.empty() ? "" : ",") + std::string(f);
      throw InputError(csv.path(), rows[0].line, "header", "expected columns named 'x' and 'y', found '" + found + "'");
    }
    cols.x = *x;
    cols.y = *y;
    cols.count = rows[0].fields.size();
  }
  std::vector<NormalisedPoint> points;
  for (std::size_t r = first; r < rows.size(); ++r) {
    const CsvRow& row = rows[r];
    if (row.fields.size() != cols.count) {
      p.error(csv.path(), row.line, "",
              "expected " + std::to_string(cols.count) + " fields" + (cols.header ? " as in the header" : " (x,y)") +
                  ", found " + std::to_string(row.fields.size()));
      continue;
    }
    if (cols.valid) {
      auto v = parse_int(row.fields[*cols.valid]);
      if (!v || (*v != 0 && *v != 1)) {
        p.error(csv.path(), row.line, "valid", "expected 0 or 1, found " + describe_field(row.fields[*cols.valid]));
        continue;
      }
      if (*v == 0) continue;
    }
    auto x = coordinate(csv, row, cols.x, "x", p);
    auto y = coordinate(csv, row, cols.y, "y", p);
    if (x && y) points.push_back({*x, *y});
  }
  if (p.has_errors()) throw InputError(p);
  if (points.empty())
    throw InputError(
        csv.path(), 0, "",
        "expected at least one fixation point, found " + std::string(cols.valid ? "only rows with valid = 0" : "none"));
  return points;
}

}  // namespace gd
