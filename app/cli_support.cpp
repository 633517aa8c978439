#include "app/cli_support.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "core/util/clock.hpp"
#include "core/util/csv.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

void print_problems(const Problems& problems) {
  for (const auto& line : problems.lines()) std::cerr << (line + "\n");  // a line in one write (ranks share stderr)
}

nlohmann::json problems_json(const Problems& p) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& x : p.items())
    a.push_back({{"severity", x.severity == Severity::error ? "error" : "warning"},
                 {"file", x.file},
                 {"line", x.line},
                 {"field", x.field},
                 {"message", x.message}});
  return a;
}

int guarded(const std::function<int()>& body, bool json) {
  auto refuse = [&](const Problems& p) {
    if (json) std::cout << nlohmann::json{{"ok", false}, {"problems", problems_json(p)}}.dump(2) << "\n";
    return exit_failed;
  };
  try {
    return body();
  } catch (const InputError& e) {
    print_problems(e.problems());
    return refuse(e.problems());
  } catch (const IoError& e) {
    std::cerr << e.what() << "\n";
    Problems p;
    p.error("", 0, "", e.what());
    return refuse(p);
  } catch (const std::exception& e) {
    std::cerr << "gazedrop: error: " << e.what() << "\n";
    Problems p;
    p.error("", 0, "", e.what());
    return refuse(p);
  }
}

namespace {
bool quiet_progress = false;
// Seconds between progress lines when stderr is not a terminal: 5, or GAZEDROP_PROGRESS_SECONDS.
double log_every() {
  static const double every = [] {
    const char* v = std::getenv("GAZEDROP_PROGRESS_SECONDS");
    const auto parsed = v ? parse_double(v) : std::nullopt;
    return parsed && *parsed >= 0 && *parsed <= 3600 ? *parsed : 5.0;
  }();
  return every;
}
}  // namespace

void Progress::set_quiet(bool quiet) { quiet_progress = quiet; }
bool Progress::quiet() { return quiet_progress; }

Progress::Progress(std::string label, long total)
    : label_(std::move(label)), total_(total), tty_(::isatty(2) == 1), start_(now_s()) {}

Progress::~Progress() { finish(); }

std::string Progress::eta(double frac, double elapsed) const {
  if (!(frac > 0.01) || frac >= 1) return "";
  return " eta " + std::to_string(static_cast<long>(elapsed / frac - elapsed)) + "s";
}

void Progress::update(long done, const std::string& note) {
  if (quiet_progress || finished_) return;
  const double t = now_s();
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const double elapsed = t - start_;
  if (!tty_) {
    if (t - (last_draw_ < 0 ? start_ : last_draw_) < log_every()) return;
    last_draw_ = t;
    std::fprintf(stderr, "%s: %ld/%ld (%d%%) %lds elapsed%s%s%s\n", label_.c_str(), done, total_,
                 static_cast<int>(100 * frac), static_cast<long>(elapsed), eta(frac, elapsed).c_str(),
                 note.empty() ? "" : " ", note.c_str());
    std::fflush(stderr);
    return;
  }
  if (done < total_ && t - last_draw_ < 0.1) return;
  last_draw_ = t;
  int width = 30, filled = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(static_cast<std::size_t>(width), '.');
  std::fprintf(stderr, "\r%s [%s] %ld/%ld%s %s\033[K", label_.c_str(), bar.c_str(), done, total_,
               eta(frac, elapsed).c_str(), note.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_ && last_draw_ >= 0) std::fprintf(stderr, "\r\033[K");
}

}  // namespace gd::app
