#include "core/import/data_rows.hpp"

#include <cmath>

#include "core/util/csv.hpp"

namespace gd {

std::string missing_columns(std::initializer_list<std::pair<int, std::string_view>> columns) {
  std::string missing;
  for (const auto& [index, name] : columns)
    if (index < 0) missing += (missing.empty() ? "" : ", ") + std::string(name);
  return missing;
}

DataRows::DataRows(TableReader& in, RowFields fields, ImportReport& report, bool current_is_data)
    : in_(in), fields_(std::move(fields)), report_(report), pending_(current_is_data) {}

bool DataRows::next() {
  if (pending_) {
    pending_ = false;
  } else if (!in_.next()) {
    return false;
  }
  first_ = !started_;
  started_ = true;
  ++report_.rows_read;
  return true;
}

bool DataRows::fits() {
  const std::size_t n = in_.row().fields.size();
  const bool fit = fields_.exact ? n == fields_.count : n >= fields_.count;
  if (fit) return true;
  if (in_.last() && n < fields_.count && !(first_ && fields_.first_never_truncated)) {
    report_.rejected.add("truncated last row", line());
    return false;
  }
  error("", fields_.message ? fields_.message(in_.row())
            : fields_.exact
                ? "expected " + std::to_string(fields_.count) + " fields like the header, found " + std::to_string(n)
                : "expected at least " + std::to_string(fields_.count) + " fields, found " + std::to_string(n));
  return false;
}

void DataRows::error(const std::string& field, const std::string& message) {
  problems_.error(in_.path(), line(), field, message);
}

std::optional<double> DataRows::finite_number(int column, const std::string& name, const std::string& expected) {
  auto v = parse_double(field(column));
  if (v && std::isfinite(*v)) return v;
  error(name, "expected " + expected + ", found " + describe_field(field(column)));
  return std::nullopt;
}

bool DataRows::position(int cx, int cy, const std::string& x_name, const std::string& y_name,
                        const std::string& expected, double& x, double& y) {
  auto number = [&](int c) { return field(c).empty() ? std::optional<double>(NAN) : parse_double(field(c)); };
  auto px = number(cx), py = number(cy);
  if (!px || !py) {
    error(!px ? x_name : y_name, "expected " + expected + ", found " + describe_field(!px ? field(cx) : field(cy)));
    return false;
  }
  x = *px;
  y = *py;
  return true;
}

void DataRows::throw_if_errors() const {
  if (problems_.has_errors()) throw InputError(problems_);
}

}  // namespace gd
