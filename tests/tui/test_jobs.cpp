// The TUI's background jobs under stress: children started while other threads run the system BLAS
// (OpenBLAS's fork handler), a worker stuck in a call that never returns, cancelling and quitting
// while a retraining or an export runs, and a read-only drive that must stay unwritten.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <opencv2/core.hpp>
#include <thread>

#include "app/processes.hpp"
#include "app/tui/controller.hpp"
#include "app/tui/retrain_job.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/infer/predictor.hpp"
#include "core/nn/driving_model.hpp"
#include "core/nn/pilotnet.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<int> g_fork_handlers{0};

fs::path script(const fs::path& p, const std::string& body) {
  test::write_text(p, "#!/bin/sh\n" + body + "\n");
  ::chmod(p.c_str(), 0755);
  return p;
}

// Runs a RetrainJob with `exe` to its end (train, eval before, eval after).
void run_job_to_end(const fs::path& dir, const fs::path& exe) {
  app::RetrainRequest r;
  r.executable = exe;
  r.dataset = dir;
  r.current_model = dir / "m.gdm";
  r.out = dir / "out.gdm";
  r.log = dir / "out.log";
  app::RetrainJob job(r);
  for (int i = 0; i < 500 && !job.finished(); ++i) {
    job.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(job.finished());
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

TEST(TuiJobs, ChildrenStartWithoutRunningForkHandlers) {
  // A library's fork handler (OpenBLAS has one) must never run when the TUI starts a child.
  static bool registered = false;
  if (!registered) {
    ::pthread_atfork([] { ++g_fork_handlers; }, nullptr, nullptr);
    registered = true;
  }
  test::TempDir tmp;
  g_fork_handlers = 0;
  run_job_to_end(tmp.path(), script(tmp / "ok", "exit 0"));
  EXPECT_EQ(g_fork_handlers.load(), 0) << "a child was started with fork()";
}

TEST(TuiJobs, ChildrenStartWhileAnotherThreadRunsTheSystemBlas) {
  // With OpenBLAS as libblas, a fork() here tore its thread pool down under the running cv::gemm:
  // the BLAS thread spun forever (and the fork itself could block). The alarm ends a hung run.
  ::alarm(static_cast<unsigned>(test::budget(60)));
  test::TempDir tmp;
  const fs::path exe = script(tmp / "ok", "exit 0");
  std::atomic<bool> stop{false};
  std::atomic<long> products{0};
  auto blas = std::async(std::launch::async, [&] {
    cv::Mat a(300, 30, CV_32F, cv::Scalar(1)), b(30, 300, CV_32F, cv::Scalar(1));
    while (!stop) {
      cv::Mat c = a * b;  // cv::gemm: the system BLAS
      ++products;
    }
  });
  for (int i = 0; i < 8; ++i) run_job_to_end(tmp.path(), exe);
  stop = true;
  const bool finished = blas.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
  if (!finished) {
    ADD_FAILURE() << "the BLAS thread hung after " << products << " products while children were started";
    std::fflush(nullptr);
    ::_exit(1);  // it cannot be joined
  }
  ::alarm(0);
  EXPECT_GT(products.load(), 0);
}

// :retrain through the config's retrain_mpi: two ranks train under mpirun, the progress comes on
// mpirun's standard output from rank 0, and the job ends with the retrained model evaluated.
TEST(TuiJobs, RetrainThroughMpirunShowsProgressAndEnds) {
  if (!app::built_with_mpi()) GTEST_SKIP() << "built without MPI (GAZEDROP_MPI off)";
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 60;
  fixture::write_fixture_dataset(tmp / "ds", o);
  auto t = test::run(std::string(GAZEDROP_BIN) + " train " + test::shell_quote((tmp / "ds").string()) +
                     " --epochs 1 --batch 16 --out " + test::shell_quote((tmp / "m.gdm").string()));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  app::RetrainRequest r;
  r.executable = GAZEDROP_BIN;
  r.launcher = {"env",
                "ASAN_OPTIONS=detect_leaks=0",
                "OMPI_MCA_btl_vader_single_copy_mechanism=none",
                "mpirun",
                "--allow-run-as-root",
                "--oversubscribe",
                "-np",
                "2"};
  r.dataset = tmp / "ds";
  r.current_model = tmp / "m.gdm";
  r.out = tmp / "r.gdm";
  r.log = tmp / "r.log";
  r.epochs = 2;
  app::RetrainJob job(r);
  const auto start = Clock::now();
  while (!job.finished() && seconds_since(start) < test::budget(120)) {
    job.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(job.phase(), app::RetrainJob::Phase::done) << job.message() << "\n" << test::read_text(tmp / "r.log");
  ASSERT_FALSE(job.epochs().empty());
  EXPECT_EQ(job.epochs().back().epoch, 2);
  EXPECT_TRUE(std::isfinite(job.after().seen));
  EXPECT_NE(test::read_text(tmp / "r.log").find("2 processes, 8 shards"), std::string::npos)
      << test::read_text(tmp / "r.log");
}

struct StuckWorkerTest : ::testing::Test {
  test::TempDir tmp;
  fs::path model = tmp / "m.gdm";
  std::optional<Drive> drive;
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 20;
    fixture::write_fixture_drive(tmp / "T1_01", o);
    Problems p;
    drive.emplace(Drive::open(tmp / "T1_01", p));
    nn::ThreadPool pool(1);
    nn::PilotNet follow(pool, 11), overtake(pool, 22);
    nn::DrivingModelInfo info;
    info.variant = nn::DropoutVariant::estimated;
    info.dp = 0.7f;
    info.follow.status = nn::NetworkStatus::trained;
    info.overtake.status = nn::NetworkStatus::trained;
    nn::save_driving_model(model, info, follow, &overtake);
  }
};

TEST_F(StuckWorkerTest, TeardownNeverWaitsForACallThatNeverReturns) {
  // The estimated maps come from a call that never returns and ignores the cancel flag, as the
  // worker did inside a dead BLAS pool: destroying the worker must still return promptly.
  std::atomic<bool> entered{false};
  PredictionSettings ps;
  ps.threads = 1;
  ps.mc_passes = 2;
  auto predictor = load_predictor(model, ps, nullptr, [&entered](const Drive&, long) -> cv::Mat {
    entered = true;
    for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
  });
  const int abandoned_before = app::PredictionWorker::abandoned_threads();
  auto worker = std::make_unique<app::PredictionWorker>(std::move(predictor), nullptr);
  app::PredictionJob job;
  job.id = 1;
  job.source = &*drive;
  job.known.assign(20, FramePrediction{});
  job.order = {0, 1, 2, 3};
  job.save_cache = false;
  worker->submit(job);
  for (int i = 0; i < 500 && !entered; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(entered);
  const auto t0 = Clock::now();
  worker.reset();
  EXPECT_LT(seconds_since(t0), app::PredictionWorker::stop_timeout_s + test::budget(1.0));
  EXPECT_EQ(app::PredictionWorker::abandoned_threads(), abandoned_before + 1);
}

// A dataset with a trained model, opened in a controller.
struct JobsTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  std::optional<app::ReviewSession> session;
  ui::AppState state;
  std::optional<app::Controller> ctl;

  void make_dataset(long frames) {
    fixture::FixtureOptions o;
    o.frames = frames;
    fixture::write_fixture_drive(ds / "T1_01", o);
    test::write_text(ds / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[]})");
    auto t = test::run(std::string(GAZEDROP_BIN) + " train " + test::shell_quote(ds.string()) +
                       " --epochs 1 --batch 16 --out " + test::shell_quote((ds / "models" / "m.gdm").string()));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    test::write_text(ds / "dataset.json",
                     R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm"})");
  }
  void open() {
    Problems p;
    session.emplace(app::ReviewSession::open({ds}, p, {false}));
    ctl.emplace(*session, state, ui::Keymap::defaults());
    ctl->set_executable(GAZEDROP_BIN);
  }
  void keys(const std::string& s) {
    for (char c : s) ctl->on_key(c == '\n' ? '\r' : c);
  }
  template <class F>
  bool poll_until(F done, double seconds) {  // seconds in Release, scaled for this build
    seconds = test::budget(seconds);
    const auto t0 = Clock::now();
    while (seconds_since(t0) < seconds) {
      ctl->poll_jobs();
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
};

TEST_F(JobsTest, RetrainWhileTheWorkerComputesFinishesAndSwitchesTheModel) {
  // The MC worker computes predictions (real gaze maps) while :retrain starts its children and,
  // when done, load_model stops the worker: this hung with fork() and OpenBLAS.
  ::alarm(static_cast<unsigned>(test::budget(240)));
  make_dataset(60);
  open();
  ASSERT_TRUE(ctl->load_model(session->model_path())) << state.message;
  keys("10li5lo:retrain epochs=1\n");
  ASSERT_NE(ctl->retrain_job(), nullptr) << state.message;
  EXPECT_TRUE(poll_until([&] { return ctl->retrain_job() == nullptr; }, 200)) << state.message;
  EXPECT_NE(state.message.find("retrained:"), std::string::npos) << state.message;
  EXPECT_TRUE(fs::exists(ds / "models" / "retrained-1.gdm"));
  ::alarm(0);
}

TEST_F(JobsTest, CancelDeletesTheHalfWrittenModel) {
  make_dataset(60);
  open();
  ASSERT_TRUE(ctl->load_model(session->model_path())) << state.message;
  keys("10li5lo:retrain epochs=1000\n");
  ASSERT_NE(ctl->retrain_job(), nullptr) << state.message;
  // The follow network's first epoch is saved: the file exists, its overtake network untrained.
  ASSERT_TRUE(poll_until([&] { return fs::exists(ds / "models" / "retrained-1.gdm"); }, 120)) << state.message;
  keys(":cancel export\n");  // by name: the other job is not touched
  EXPECT_NE(state.message.find("nothing to cancel: no export is running"), std::string::npos) << state.message;
  ASSERT_NE(ctl->retrain_job(), nullptr);
  keys(":cancel retrain\n");
  EXPECT_NE(state.message.find("cancelling the retraining"), std::string::npos) << state.message;
  EXPECT_TRUE(poll_until([&] { return ctl->retrain_job() == nullptr; }, 10)) << state.message;
  EXPECT_NE(state.message.find("cancelled"), std::string::npos) << state.message;
  EXPECT_FALSE(fs::exists(ds / "models" / "retrained-1.gdm"));
  for (const auto& e : fs::directory_iterator(ds / "models"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(JobsTest, QuitWhileRetrainingAsksThenStopsTheChildAndDeletesTheModel) {
  make_dataset(60);
  open();
  ASSERT_TRUE(ctl->load_model(session->model_path())) << state.message;
  keys("10li5lo:retrain epochs=1000\n");
  ASSERT_NE(ctl->retrain_job(), nullptr) << state.message;
  ASSERT_TRUE(poll_until([&] { return fs::exists(ds / "models" / "retrained-1.gdm"); }, 120)) << state.message;
  keys("q");
  EXPECT_FALSE(ctl->quit()) << "q quit while a retraining runs, without asking";
  EXPECT_EQ(state.mode, ui::Mode::confirm_quit);
  ASSERT_GE(state.quit_jobs.size(), 1u);  // and the MC job, if it still runs
  EXPECT_NE(state.quit_jobs[0].name.find("retrained-1.gdm"), std::string::npos);
  EXPECT_NE(state.quit_jobs[0].effect.find("partial model file is deleted"), std::string::npos);
  keys("\x1b");
  EXPECT_FALSE(ctl->quit());
  keys("qy");
  EXPECT_TRUE(ctl->quit());
  const auto t0 = Clock::now();
  ctl.reset();
  EXPECT_LT(seconds_since(t0), test::budget(3.0)) << "quitting waited for the retraining";
  EXPECT_FALSE(fs::exists(ds / "models" / "retrained-1.gdm"));
}

TEST_F(JobsTest, ExportIsCancellableAndQuittingDuringItAsksAndNeverFreezes) {
  make_dataset(400);
  open();
  state.export_dir = (tmp / "export").string();
  keys("i399lo");  // one overtake segment over the whole drive
  keys("200hE");
  ASSERT_NE(state.message.find("exporting"), std::string::npos) << state.message;
  ctl->poll_jobs();
  ASSERT_FALSE(state.jobs.empty()) << "the export finished at once: make it longer";
  // q asks and returns at once (the export goes on meanwhile).
  auto t0 = Clock::now();
  keys("q");
  EXPECT_LT(seconds_since(t0), test::budget(0.5));
  EXPECT_EQ(state.mode, ui::Mode::confirm_quit);
  ASSERT_EQ(state.quit_jobs.size(), 1u);
  EXPECT_EQ(state.quit_jobs[0].name.find("an export ("), 0u) << state.quit_jobs[0].name;
  EXPECT_NE(state.quit_jobs[0].effect.find("before its next frame; the files it wrote stay"), std::string::npos);
  keys("\x1b:cancel\n");
  EXPECT_NE(state.message.find("cancelling the export"), std::string::npos) << state.message;
  t0 = Clock::now();
  EXPECT_TRUE(poll_until([&] { return state.jobs.empty(); }, 5));
  EXPECT_LT(seconds_since(t0), test::budget(2.0));
  EXPECT_NE(state.message.find("export cancelled"), std::string::npos) << state.message;
  keys(":cancel\n");
  EXPECT_NE(state.message.find("nothing to cancel"), std::string::npos) << state.message;
  // Quitting during a second export: asked, and the teardown cancels it instead of waiting.
  keys("E");
  ctl->poll_jobs();
  ASSERT_FALSE(state.jobs.empty());
  keys("qy");
  ASSERT_TRUE(ctl->quit());
  t0 = Clock::now();
  ctl.reset();
  EXPECT_LT(seconds_since(t0), test::budget(2.0)) << "quitting waited for the export to end";
}

TEST_F(JobsTest, ReadOnlyDriveGetsNoCacheAndBecomesEditableWhenTheLockIsFree) {
  make_dataset(30);
  std::optional<DriveLock> other(DriveLock::acquire(ds / "T1_01"));  // another editor (pid: this one)
  open();
  ASSERT_FALSE(state.drive()->editable);
  const std::string pid = "pid " + std::to_string(::getpid());
  EXPECT_NE(state.message.find(pid), std::string::npos) << state.message;
  ASSERT_TRUE(ctl->load_model(session->model_path())) << state.message;
  ASSERT_TRUE(poll_until([&] { return state.jobs.empty() && !std::isnan(state.drive()->results[29].mc_var); }, 60));
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(ds / "T1_01" / ".gazedrop", ec))
    ADD_FAILURE() << "a read-only drive was written: " << e.path();
  // The other editor ends (its lock goes with it): the status line stops naming it.
  other.reset();
  EXPECT_TRUE(poll_until([&] { return state.drive()->editable; }, 5)) << state.message;
  EXPECT_EQ(state.message.find(pid), std::string::npos) << state.message;
  EXPECT_NE(state.message.find("editable now"), std::string::npos) << state.message;
  keys("3li2lo");
  EXPECT_EQ(state.drive()->unsaved_edits, 1) << state.message;
}

// :cancel mc stops the MC job and nothing restarts it (an edit, a new job) until :set mc=T; a
// wrong job name is refused, and Tab completes the names.
TEST_F(JobsTest, CancelMcStopsTheMcJobUntilSetMcRestartsIt) {
  make_dataset(400);
  open();
  ASSERT_TRUE(ctl->load_model(session->model_path())) << state.message;
  auto known = [&] {
    long n = 0;
    for (const auto& r : state.drive()->results) n += !std::isnan(r.mc_var);
    return n;
  };
  ASSERT_TRUE(poll_until([&] { return known() > 0; }, 30)) << state.message;
  ASSERT_FALSE(state.jobs.empty()) << "the MC job finished before it could be cancelled: make the drive longer";
  keys(":cancel nonsense\n");
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("expected :cancel [JOB] with JOB mc, export or retrain, found 'nonsense'"),
            std::string::npos)
      << state.message;
  keys(":cancel m\t");
  EXPECT_EQ(state.command_line, "cancel mc");
  keys("\n");
  EXPECT_NE(state.message.find("cancelling the MC job"), std::string::npos) << state.message;
  EXPECT_NE(state.message.find(":set mc=50 restarts the MC job"), std::string::npos) << state.message;
  ASSERT_TRUE(poll_until([&] { return state.jobs.empty(); }, 3)) << "the MC job is still listed";
  const long stopped_at = known();
  EXPECT_LT(stopped_at, 400);
  keys("100Gi5lo");  // an edit would restart a running job with the new labels: not a cancelled one
  EXPECT_NE(state.message.find("overtake 100-105 added"), std::string::npos) << state.message;
  poll_until([] { return false; }, 0.5);  // half a second of polling: nothing may come
  EXPECT_TRUE(state.jobs.empty());
  EXPECT_LE(known(), stopped_at);
  keys(":cancel mc\n");
  EXPECT_NE(state.message.find("nothing to cancel: the MC job is not running"), std::string::npos) << state.message;
  keys(":set mc=50\n");  // reloads the model: the job runs again, the cache gives back what was done
  ASSERT_TRUE(poll_until([&] { return !state.jobs.empty(); }, 5)) << state.message;
  EXPECT_TRUE(poll_until([&] { return known() > stopped_at; }, 30)) << state.message;
  // The unsaved edit asks; the prompt lists the running MC job with what quitting does to it.
  ASSERT_FALSE(state.jobs.empty());
  keys("q");
  EXPECT_EQ(state.mode, ui::Mode::confirm_quit);
  ASSERT_EQ(state.quit_jobs.size(), 1u);
  EXPECT_EQ(state.quit_jobs[0].name.find("the MC T=50 job ("), 0u) << state.quit_jobs[0].name;
  EXPECT_EQ(state.quit_jobs[0].effect, "stops it; what it computed is cached");
  keys("n");
  EXPECT_TRUE(ctl->quit());
}

// An export whose frame read never returns (a frame file swapped for a FIFO after the open, so that
// the decoder blocks on it): the destructor still returns within its bound and leaves the thread.
TEST(ExportTaskTest, DestructionNeverWaitsForAFrameThatNeverEnds) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  Problems p;
  const Drive drive = Drive::open(tmp / "T1_01", p);
  const fs::path fifo = tmp / "T1_01" / "frames" / "000002.png";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExportPlan plan;
  plan.out = tmp / "out";
  plan.force = true;
  plan.ranges = {{0, 9}};
  plan.what = {ExportWhat::overlay};
  const int abandoned_before = app::ExportTask::abandoned_threads();
  auto task =
      std::make_unique<app::ExportTask>(drive, Segments{}, std::vector<FramePrediction>{}, "", std::nullopt, plan);
  // Frames 0 and 1 are written; frame 2 blocks.
  const auto t_start = Clock::now();
  while (task->files_done() < 2 && seconds_since(t_start) < test::budget(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(task->files_done(), 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(task->done());
  const auto t0 = Clock::now();
  task.reset();
  EXPECT_LT(seconds_since(t0), app::ExportTask::stop_timeout_s + test::budget(1.0));
  EXPECT_GE(seconds_since(t0), app::ExportTask::stop_timeout_s * 0.9) << "it did not wait for the frame at all";
  EXPECT_EQ(app::ExportTask::abandoned_threads(), abandoned_before + 1);
  EXPECT_TRUE(fs::exists(plan.out / "T1_01_f000000_overlay.png"));  // the files written stay
  EXPECT_TRUE(fs::exists(plan.out / "T1_01_f000001_overlay.png"));
  // Unblock the reader (a writer opens and closes the FIFO): the thread ends and is no longer counted.
  const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd >= 0) ::close(fd);
  const auto t1 = Clock::now();
  while (app::ExportTask::abandoned_threads() > abandoned_before && seconds_since(t1) < test::budget(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(app::ExportTask::abandoned_threads(), abandoned_before);
  EXPECT_FALSE(fs::exists(plan.out / "T1_01_f000003_overlay.png"));  // cancelled: it stopped there
}

}  // namespace
