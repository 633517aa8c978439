// The data-row loop every text importer shares (Pupil, Tobii CSV and TSV, DR(eye)VE, DATAD, Udacity):
// the missing-columns listing of a header, rows counted into the report, the field count with the
// truncated-last-row rule (a cut-short last row is skipped as "truncated last row", any other short
// row is an error), and the fields most formats have: a finite time, and an x, y where an empty field
// means NaN (tracking lost). Problems are collected per row and thrown together at the end.
#pragma once
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/import/import_report.hpp"
#include "core/import/table_reader.hpp"
#include "core/util/problem.hpp"

namespace gd {

// The names of the columns not found (index < 0), as refuse_header lists them: "a, b"; empty when all are.
std::string missing_columns(std::initializer_list<std::pair<int, std::string_view>> columns);

// How many fields a data row needs.
struct RowFields {
  std::size_t count = 0;
  bool exact = false;  // exactly `count` (the header's; a longer last row is an error too), else at least
  // A short first data row is an error even when it is also the last (files whose first row may be
  // data: one short row is no recording cut short).
  bool first_never_truncated = false;
  // The message for a row that does not fit; by default "expected at least N fields, found M", or with
  // `exact` "expected N fields like the header, found M".
  std::function<std::string(const CsvRow&)> message = {};
};

class DataRows {
 public:
  // On a reader after start_table (and after the header row, if any). With `current_is_data` the
  // reader's current row is the first data row (a file without a header).
  DataRows(TableReader& in, RowFields fields, ImportReport& report, bool current_is_data = false);

  // Advances to the next data row and counts it in report.rows_read; false at the end.
  bool next();
  // Whether the current row has the fields it needs; if not, records it (truncated last row, or an
  // error) and the caller skips it.
  bool fits();
  bool first() const { return first_; }  // the current row is the first data row
  const CsvRow& row() const { return in_.row(); }
  long line() const { return in_.row().line; }
  std::string_view field(int column) const { return in_.row().fields[static_cast<std::size_t>(column)]; }
  // Reserves room for the file's rows (call on the first row: the estimate needs some bytes read).
  template <class T>
  void reserve(std::vector<T>& v) const {
    v.reserve(in_.estimated_rows());
  }

  // Records an error at the current row: path:line: field: message.
  void error(const std::string& field, const std::string& message);
  // The field at `column` as a finite number; else records "expected <expected>, found ..." under
  // `name` and returns nullopt.
  std::optional<double> finite_number(int column, const std::string& name, const std::string& expected);
  // x and y at columns cx, cy, an empty field (or NaN) meaning lost; false after recording "expected
  // <expected>, found ..." under the name of the first that is not a number.
  bool position(int cx, int cy, const std::string& x_name, const std::string& y_name, const std::string& expected,
                double& x, double& y);

  const std::string& path() const { return in_.path(); }
  // Throws every problem recorded, if any.
  void throw_if_errors() const;

 private:
  TableReader& in_;
  RowFields fields_;
  ImportReport& report_;
  Problems problems_;
  bool pending_ = false, first_ = false, started_ = false;
};

}  // namespace gd
