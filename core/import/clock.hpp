// The wall clocks that recordings carry, for `import gaze --align clock` (docs/importers.md):
// a drive's (drive.json "clock", written by the importers that know it: Udacity's image names,
// DATAD's Unix times) and a gaze file's (Pupil's info.player.json, the Tobii Pro SDK's
// system_time_stamp, a Tobii Studio export's "Recording date" and "Recording time"). A clock is
// seconds since 1970-01-01 00:00 of its zone: "utc", or "local" (a wall clock whose zone the file
// does not say, as Udacity's names and Tobii Studio's header are).
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <utility>

namespace gd {

struct DriveMeta;

struct Clock {
  double t0_s = 0;     // the clock's reading at the drive's t = 0 (a drive) or at raw time 0 (a gaze file: add it)
  std::string zone;    // "utc" | "local"
  std::string source;  // "the Udacity image names", "info.player.json start_time_system_s", ...
  // A date like 3/12/2012 reads as March 12 or 3 December: t0_s is month/day, this the other.
  std::optional<double> other_t0_s;
};

inline Clock make_clock(double t0_s, std::string zone, std::string source) {
  Clock c;
  c.t0_s = t0_s;
  c.zone = std::move(zone);
  c.source = std::move(source);
  return c;
}
nlohmann::json to_json(const Clock& c);
// The drive's clock from drive.json's "clock" object; nullopt when absent or malformed.
std::optional<Clock> drive_clock(const DriveMeta& meta);
// "2016-12-01 13:36:26.302 local" (or "UTC").
std::string clock_text(double s, const std::string& zone);
// "+01:00" -> 3600; nullopt when malformed (the zone of a local clock: local = UTC + it).
std::optional<double> parse_zone_offset(const std::string& s);
// A Tobii Studio header's "Recording date" ("3/12/2012", "2012-03-12", "12.03.2012") and "Recording
// time" ("13:13:39:000", "13:13:39.000"): the local clock at its time 0. Nothing when either is
// missing or malformed.
std::optional<Clock> clock_from_date_time(const std::string& date, const std::string& time);
// Days since 1970-01-01 of a proleptic Gregorian date.
long days_from_civil(long y, unsigned m, unsigned d);

}  // namespace gd
