#include "app/tui/retrain_job.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd::app {

RetrainJob::RetrainJob(RetrainRequest r) : req_(std::move(r)) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw IoError(errno_message("cannot create a pipe for the training progress", req_.log));
  try {
    std::vector<std::string> args = req_.launcher;
    const bool launched = !args.empty();
    args.insert(args.end(), {req_.executable.string(), "train", req_.dataset.string(), "--init",
                             req_.current_model.string(), "--out", req_.out.string(), "--epochs",
                             std::to_string(req_.epochs), "--threads", "1", "--progress-fd", launched ? "1" : "3"});
    child_ = launched ? spawn(args, -1, fds[1]) : spawn(args, fds[1], -1);
  } catch (...) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw;
  }
  train_pid_ = child_;
  ::close(fds[1]);
  pipe_ = fds[0];
  ::fcntl(pipe_, F_SETFL, O_NONBLOCK);
}

namespace {

// Waits up to `seconds` for the child to exit; true when it was reaped.
bool reap_within(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (true) {
    pid_t r = ::waitpid(pid, nullptr, WNOHANG);
    if (r == pid || (r < 0 && errno != EINTR)) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

RetrainJob::~RetrainJob() {
  // Never blocks for long: the train child stops after its current step on SIGTERM; one that does
  // not within a second is killed.
  if (child_ > 0) {
    ::kill(child_, SIGTERM);
    if (!reap_within(child_, 1.0)) {
      ::kill(child_, SIGKILL);
      reap_within(child_, 5.0);
    }
    child_ = -1;
  }
  if (pipe_ >= 0) ::close(pipe_);
  // Kept: a model that became current (done), and one whose training completed but whose
  // evaluation failed (whole, not current). Anything cancelled, stopped or failed in training goes.
  if (phase_ != Phase::done && !(phase_ == Phase::failed && trained_)) remove_partial_model();
}

void RetrainJob::remove_partial_model() const {
  std::error_code ec;
  std::filesystem::remove(req_.out, ec);
  // What atomic_write_file of the train child leaves when it is killed inside a write.
  if (train_pid_ > 0)
    std::filesystem::remove(
        req_.out.parent_path() / ("." + req_.out.filename().string() + ".tmp." + std::to_string(train_pid_)), ec);
}

// posix_spawn, not fork: a fork in this threaded process runs the libraries' fork handlers (OpenBLAS
// tears its thread pool down under a running call in the MC worker) and copies locks held by other
// threads; posix_spawn runs none of that (docs/review-tui.md, "Background jobs").
pid_t RetrainJob::spawn(const std::vector<std::string>& args, int progress_fd, int stdout_fd) {
  int log = ::open(req_.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw IoError(errno_message("cannot open the retraining log", req_.log));
  // Above fd 3, so that dup2 onto 0..3 never meets a source that is itself a target.
  int progress = progress_fd >= 0 ? ::fcntl(progress_fd, F_DUPFD_CLOEXEC, 10) : -1;
  int out = stdout_fd >= 0 ? ::fcntl(stdout_fd, F_DUPFD_CLOEXEC, 10) : -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, out >= 0 ? out : log, 1);
  posix_spawn_file_actions_adddup2(&fa, log, 2);
  if (progress >= 0) posix_spawn_file_actions_adddup2(&fa, progress, 3);
  // The child starts with default signal handling and nothing blocked, whatever the TUI installed.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, none;
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGWINCH}) sigaddset(&defaults, sig);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  // spawnp: a launcher (mpirun) is found on PATH; this gazedrop is given by its full path.
  int rc = ::posix_spawnp(&pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(log);
  if (progress >= 0) ::close(progress);
  if (out >= 0) ::close(out);
  if (rc != 0) {
    errno = rc;
    throw IoError(errno_message("cannot start the training process", args.front()));
  }
  // Low priority (nice 10), set from here: posix_spawn has no attribute for it.
  [[maybe_unused]] int prio = ::setpriority(PRIO_PROCESS, static_cast<id_t>(pid), 10);
  return pid;
}

double RetrainJob::fraction() const {
  if (phase_ == Phase::done) return 1.0;
  if (epochs_total_ <= 0 || steps_ <= 0) return 0.0;
  // Both networks train for epochs_total epochs; the follow one first.
  double within =
      (static_cast<double>(epoch_ - 1) + static_cast<double>(step_) / static_cast<double>(steps_)) / epochs_total_;
  return network_ == "overtake" ? 0.5 + 0.5 * within : 0.5 * within;
}

void RetrainJob::handle_line(const std::string& line) {
  if (phase_ != Phase::training) {
    eval_out_ += line + "\n";
    return;
  }
  Problems ignored;  // a line that is not a progress event (depth and duplicate keys refused as in files)
  const auto parsed = parse_json(line, "retrain output", ignored, 0);
  if (!parsed || !parsed->is_object()) return;
  const nlohmann::json& j = *parsed;
  std::string ev = j.value("event", "");
  if (ev == "step" || ev == "epoch") {
    network_ = j.value("network", "");
    epoch_ = j.value("epoch", 0);
    epochs_total_ = j.value("epochs", 0);
    step_ = j.value("step", 0L);
    steps_ = j.value("steps", 0L);
    loss_ = j.value("loss", NAN);
    eta_s_ = j.value("eta_s", NAN);
    if (ev == "epoch") epochs_.push_back({network_, epoch_, loss_, j.value("val_mae", NAN)});
  }
}

void RetrainJob::fail(const std::string& why) {
  phase_ = Phase::failed;
  message_ = why;
}

std::string RetrainJob::log_tail() const {
  std::string text;
  try {
    text = read_file(req_.log);
  } catch (const std::exception&) {
    return "";
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

void RetrainJob::start_eval(bool after) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return fail("cannot create a pipe for the evaluation");
  eval_after_ = after;
  eval_out_.clear();
  const auto& model = after ? req_.out : req_.current_model;
  try {
    child_ = spawn({req_.executable.string(), "eval", req_.dataset.string(), "--model", model.string(), "--threads",
                    "1", "--json"},
                   -1, fds[1]);
  } catch (const IoError& e) {
    ::close(fds[0]);
    ::close(fds[1]);
    return fail(e.what());
  }
  ::close(fds[1]);
  pipe_ = fds[0];
  ::fcntl(pipe_, F_SETFL, O_NONBLOCK);
  phase_ = Phase::evaluating;
}

bool RetrainJob::poll() {
  if (finished() && child_ < 0) return false;
  bool changed = false;
  // A cancelled child that is still busy after a few seconds (loading the data) is killed.
  if (phase_ == Phase::cancelled && child_ > 0 &&
      std::chrono::steady_clock::now() - cancelled_at_ > std::chrono::seconds(3))
    ::kill(child_, SIGKILL);
  if (pipe_ >= 0) {
    char buf[4096];
    ssize_t n;
    while ((n = ::read(pipe_, buf, sizeof buf)) > 0) {
      buffer_.append(buf, static_cast<std::size_t>(n));
      changed = true;
    }
    for (std::size_t nl; (nl = buffer_.find('\n')) != std::string::npos;) {
      handle_line(buffer_.substr(0, nl));
      buffer_.erase(0, nl + 1);
    }
  }
  if (child_ > 0) {
    int status = 0;
    pid_t r = ::waitpid(child_, &status, WNOHANG);
    if (r == child_) {
      child_ = -1;
      changed = true;
      // Drain what is left, then close.
      if (pipe_ >= 0) {
        char buf[4096];
        ssize_t n;
        while ((n = ::read(pipe_, buf, sizeof buf)) > 0) buffer_.append(buf, static_cast<std::size_t>(n));
        if (!buffer_.empty()) handle_line(buffer_);
        buffer_.clear();
        ::close(pipe_);
        pipe_ = -1;
      }
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      std::string how = WIFSIGNALED(status)
                            ? std::string("killed by signal ") + std::to_string(WTERMSIG(status))
                            : "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
      if (phase_ == Phase::cancelled) {
        remove_partial_model();  // a cancelled run never becomes a model
      } else if (phase_ == Phase::training) {
        trained_ = ok;
        if (ok)
          start_eval(false);
        else
          fail("training failed (" + how + "): " + log_tail());
      } else if (phase_ == Phase::evaluating) {
        Problems ignored;
        const nlohmann::json j = parse_json(eval_out_, "eval output", ignored, 0).value_or(nlohmann::json());
        MaePair m;
        if (ok && j.is_object()) {
          auto get = [&](const char* k) {
            return j.contains(k) && j[k].contains("mae_deg") && j[k]["mae_deg"].is_number()
                       ? j[k]["mae_deg"].get<double>()
                       : NAN;
          };
          m = {get("seen"), get("unseen")};
        }
        if (!ok) {
          fail("evaluation failed (" + how + "): " + log_tail());
        } else if (!eval_after_) {
          before_ = m;
          start_eval(true);
        } else {
          after_ = m;
          phase_ = Phase::done;
        }
      }
    }
  }
  return changed;
}

void RetrainJob::cancel() {
  if (finished()) return;
  phase_ = Phase::cancelled;
  message_ = "cancelled; the current model is unchanged";
  cancelled_at_ = std::chrono::steady_clock::now();
  if (child_ > 0) ::kill(child_, SIGINT);
}

}  // namespace gd::app
