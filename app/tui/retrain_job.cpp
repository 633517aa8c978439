#include "app/tui/retrain_job.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd::app {

RetrainJob::RetrainJob(RetrainRequest r) : req_(std::move(r)) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw IoError(errno_message("cannot create a pipe for the training progress", req_.log));
  child_ = spawn({req_.executable.string(), "train", req_.dataset.string(), "--init", req_.current_model.string(), "--out",
                  req_.out.string(), "--epochs", std::to_string(req_.epochs), "--threads", "1", "--progress-fd", "3"},
                 fds[1], -1);
  ::close(fds[1]);
  pipe_ = fds[0];
  ::fcntl(pipe_, F_SETFL, O_NONBLOCK);
}

RetrainJob::~RetrainJob() {
  if (child_ > 0) {
    ::kill(child_, SIGTERM);
    ::waitpid(child_, nullptr, 0);
  }
  if (pipe_ >= 0) ::close(pipe_);
}

pid_t RetrainJob::spawn(const std::vector<std::string>& args, int progress_fd, int stdout_fd) {
  int log = ::open(req_.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw IoError(errno_message("cannot open the retraining log", req_.log));
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    throw IoError(errno_message("cannot start the training process", req_.executable));
  }
  if (pid == 0) {
    // The child: low priority, no terminal, logs to the file, progress on fd 3.
    [[maybe_unused]] int rc = ::setpriority(PRIO_PROCESS, 0, 10);
    int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    ::dup2(stdout_fd >= 0 ? stdout_fd : log, 1);
    ::dup2(log, 2);
    if (progress_fd >= 0) ::dup2(progress_fd, 3);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(log);
  return pid;
}

double RetrainJob::fraction() const {
  if (phase_ == Phase::done) return 1.0;
  if (epochs_total_ <= 0 || steps_ <= 0) return 0.0;
  // Both networks train for epochs_total epochs; the follow one first.
  double within = (static_cast<double>(epoch_ - 1) + static_cast<double>(step_) / static_cast<double>(steps_)) / epochs_total_;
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
    child_ = spawn({req_.executable.string(), "eval", req_.dataset.string(), "--model", model.string(), "--threads", "1", "--json"},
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
      std::string how = WIFSIGNALED(status) ? std::string("killed by signal ") + std::to_string(WTERMSIG(status))
                                            : "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
      if (phase_ == Phase::cancelled) {
        std::error_code ec;
        std::filesystem::remove(req_.out, ec);  // a cancelled run never becomes a model
      } else if (phase_ == Phase::training) {
        if (ok) start_eval(false);
        else fail("training failed (" + how + "): " + log_tail());
      } else if (phase_ == Phase::evaluating) {
        Problems ignored;
        const nlohmann::json j = parse_json(eval_out_, "eval output", ignored, 0).value_or(nlohmann::json());
        MaePair m;
        if (ok && j.is_object()) {
          auto get = [&](const char* k) {
            return j.contains(k) && j[k].contains("mae_deg") && j[k]["mae_deg"].is_number() ? j[k]["mae_deg"].get<double>() : NAN;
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
  if (child_ > 0) ::kill(child_, SIGINT);
}

}  // namespace gd::app
