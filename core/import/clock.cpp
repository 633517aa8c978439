#include "core/import/clock.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/util/csv.hpp"

namespace gd {

// H. Hinnant's days_from_civil.
long days_from_civil(long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long>(doe) - 719468;
}

nlohmann::json to_json(const Clock& c) { return {{"t0_s", c.t0_s}, {"zone", c.zone}, {"source", c.source}}; }

std::optional<Clock> drive_clock(const DriveMeta& meta) {
  if (!meta.extra.is_object() || !meta.extra.contains("clock")) return std::nullopt;
  const auto& j = meta.extra["clock"];
  if (!j.is_object() || !j.contains("t0_s") || !j["t0_s"].is_number() || !j.contains("zone") || !j["zone"].is_string())
    return std::nullopt;
  Clock c;
  c.t0_s = j["t0_s"].get<double>();
  c.zone = j["zone"].get<std::string>();
  if (j.contains("source") && j["source"].is_string()) c.source = j["source"].get<std::string>();
  if (!std::isfinite(c.t0_s) || (c.zone != "utc" && c.zone != "local")) return std::nullopt;
  return c;
}

std::string clock_text(double s, const std::string& zone) {
  if (!std::isfinite(s)) return "?";
  const double whole = std::floor(s);
  long long days = static_cast<long long>(std::floor(whole / 86400));
  long long sod = static_cast<long long>(whole) - days * 86400;
  // civil_from_days (Hinnant)
  long long z = days + 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  long long y = static_cast<long long>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  y += m <= 2;
  const int ms = std::clamp(static_cast<int>(std::lround((s - whole) * 1000)), 0, 999);
  char b[128];
  std::snprintf(b, sizeof b, "%04lld-%02u-%02u %02lld:%02lld:%02lld.%03d %s", y, m, d, sod / 3600, sod / 60 % 60,
                sod % 60, ms, zone == "utc" ? "UTC" : "local");
  return b;
}

std::optional<double> parse_zone_offset(const std::string& s) {
  // [+-]HH:MM or [+-]HH
  if (s.size() < 2 || (s[0] != '+' && s[0] != '-')) return std::nullopt;
  const int sign = s[0] == '-' ? -1 : 1;
  const auto colon = s.find(':');
  auto h = parse_int(std::string_view(s).substr(1, colon == std::string::npos ? std::string::npos : colon - 1));
  std::optional<long long> m = 0LL;
  if (colon != std::string::npos) m = parse_int(std::string_view(s).substr(colon + 1));
  if (!h || !m || *h < 0 || *h > 14 || *m < 0 || *m > 59) return std::nullopt;
  return sign * static_cast<double>(*h * 3600 + *m * 60);
}

namespace {

// The numbers of a text in order ("3/12/2012" -> 3, 12, 2012).
std::vector<long> numbers_in(const std::string& s) {
  std::vector<long> out;
  long v = -1;
  for (char c : s) {
    if (c >= '0' && c <= '9') {
      v = (v < 0 ? 0 : v * 10) + (c - '0');
      if (v > 100000) return {};
    } else if (v >= 0) {
      out.push_back(v);
      v = -1;
    }
  }
  if (v >= 0) out.push_back(v);
  return out;
}

bool valid_date(long y, long m, long d) { return y >= 1970 && y <= 9999 && m >= 1 && m <= 12 && d >= 1 && d <= 31; }

}  // namespace

std::optional<Clock> clock_from_date_time(const std::string& date, const std::string& time) {
  const auto dn = numbers_in(date), tn = numbers_in(time);
  if (dn.size() != 3 || tn.size() < 3 || tn.size() > 4) return std::nullopt;
  if (tn[0] > 23 || tn[1] > 59 || tn[2] > 60 || (tn.size() == 4 && tn[3] > 999)) return std::nullopt;
  const double tod = static_cast<double>(tn[0] * 3600 + tn[1] * 60 + tn[2]) + (tn.size() == 4 ? tn[3] / 1000.0 : 0);
  auto at = [&](long y, long m, long d) {
    return static_cast<double>(days_from_civil(y, static_cast<unsigned>(m), static_cast<unsigned>(d))) * 86400 + tod;
  };
  Clock c;
  c.zone = "local";
  c.source = "the export's Recording date and Recording time";
  if (dn[0] > 31) {  // year first
    if (!valid_date(dn[0], dn[1], dn[2])) return std::nullopt;
    c.t0_s = at(dn[0], dn[1], dn[2]);
    return c;
  }
  const bool dot = date.find('.') != std::string::npos;  // 12.03.2012: day first (European)
  const long a = dn[0], b = dn[1], y = dn[2];
  const long m = dot ? b : a, d = dot ? a : b;
  if (valid_date(y, m, d)) {
    c.t0_s = at(y, m, d);
    if (a != b && a <= 12 && b <= 12 && valid_date(y, d, m)) c.other_t0_s = at(y, d, m);
    return c;
  }
  if (valid_date(y, d, m)) {  // 25/12/2012: only day first fits
    c.t0_s = at(y, d, m);
    return c;
  }
  return std::nullopt;
}

}  // namespace gd
