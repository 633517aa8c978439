// The labels survive kill -9 at any point: a child edits and saves at random, acknowledging each
// edit on a pipe once apply() returned; the parent kills it at a random moment, hundreds of times,
// reopens, and checks that it sees exactly the acknowledged edits (or one more, the edit in flight
// when the kill came), never one twice.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "core/labels/label_store.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

constexpr long kFrames = 500;

std::vector<bool> button() {
  std::vector<bool> b(kFrames, false);
  for (long i = 100; i < 140; ++i) b[static_cast<std::size_t>(i)] = true;
  return b;
}

// One step of a reviewer's session, chosen from the state so that it is deterministic given the rng.
// Returns true when the labels changed (an edit, an undo or a redo).
bool random_step(std::mt19937& rng, LabelStore& s) {
  auto pick = [&](long n) { return static_cast<long>(rng() % static_cast<unsigned>(std::max(1L, n))); };
  const Segments& segs = s.segments();
  int action = static_cast<int>(rng() % 100);
  try {
    if (action < 8) {
      s.save();
      return false;
    }
    if (action < 18) return !s.undo().empty();
    if (action < 24) return !s.redo().empty();
    if (segs.empty() || action < 50) {
      long start = pick(kFrames - 1), len = 1 + pick(20);
      SegmentKind k = rng() % 2 ? SegmentKind::overtake : SegmentKind::exclude;
      s.apply(LabelEdit::add({k, start, std::min(kFrames, start + len)}));
      return true;
    }
    Segment t = segs[static_cast<std::size_t>(pick(static_cast<long>(segs.size())))];
    if (action < 60)
      s.apply(LabelEdit::remove(t));
    else if (action < 70)
      s.apply(LabelEdit::set_start(t, std::max(0L, t.start - 3 + pick(7))));
    else if (action < 80)
      s.apply(LabelEdit::set_end(t, std::min(kFrames, t.end - 3 + pick(7))));
    else if (action < 85)
      s.apply(LabelEdit::split(t, t.start + 1 + pick(t.length() - 1)));
    else if (action < 90)  // an exclude cut out of the overtakes around this segment's middle
      s.apply(LabelEdit::exclude(t.start + pick(t.length()), std::min(kFrames, t.end + pick(5))));
    else
      s.apply(LabelEdit::set_kind(t, t.kind == SegmentKind::overtake ? SegmentKind::exclude : SegmentKind::overtake));
    return true;
  } catch (const std::invalid_argument&) {
    return false;  // the edit did not apply; nothing changed
  }
}

[[noreturn]] void child_main(const fs::path& dir, unsigned seed, int ack_fd) {
  Problems p;
  LabelStore s = LabelStore::open(dir, kFrames, button(), true, p, {false});
  std::mt19937 rng(seed);
  while (true) {
    if (random_step(rng, s)) {
      long count = s.edit_count();
      if (::write(ack_fd, &count, sizeof count) != sizeof count) _exit(3);
    }
  }
}

// Replays the same session in a scratch folder and returns the segments after each edit count.
std::vector<Segments> expected_states(unsigned seed, long up_to) {
  test::TempDir scratch;
  Problems p;
  LabelStore s = LabelStore::open(scratch.path(), kFrames, button(), true, p, {false});
  std::vector<Segments> states = {s.segments()};
  std::mt19937 rng(seed);
  while (static_cast<long>(states.size()) <= up_to)
    if (random_step(rng, s)) states.push_back(s.segments());
  return states;
}

TEST(LabelKill, EveryReopenYieldsExactlyTheAcknowledgedEdits) {
  std::mt19937 timing(12345);
  const int rounds = 300;
  long total_acked = 0, in_flight_seen = 0;
  for (int round = 0; round < rounds; ++round) {
    test::TempDir dir;
    unsigned seed = 1000u + static_cast<unsigned>(round);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(fds[0]);
      child_main(dir.path(), seed, fds[1]);
    }
    ::close(fds[1]);
    // A random moment within the first 15 ms of the child's life, in Release time: the child runs
    // several times slower in the sanitizer build, so the moment scales with it.
    const double delay_us = test::budget(200.0 + static_cast<double>(timing() % 15000));
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(delay_us)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended by itself in round " << round;
    long acked = 0, count = 0;
    while (::read(fds[0], &count, sizeof count) == sizeof count) acked = count;
    ::close(fds[0]);
    total_acked += acked;

    Problems p;
    LabelStore reopened = LabelStore::open(dir.path(), kFrames, button(), true, p, {false});
    ASSERT_FALSE(p.has_errors()) << p.str();
    long got = reopened.edit_count();
    ASSERT_TRUE(got == acked || got == acked + 1)
        << "round " << round << ": acknowledged " << acked << " edits, reopened with " << got;
    in_flight_seen += got == acked + 1;
    std::vector<Segments> want = expected_states(seed, got);
    ASSERT_EQ(reopened.segments(), want[static_cast<std::size_t>(got)])
        << "round " << round << " after " << got << " edits";
    // And the reopened store keeps working: one more edit and a save.
    reopened.apply(LabelEdit::restore({{SegmentKind::exclude, 0, kFrames}}, "clear"));
    reopened.save();
  }
  EXPECT_GT(total_acked, rounds) << "the children made too few edits to test anything";
  RecordProperty("acknowledged_edits", std::to_string(total_acked));
  RecordProperty("in_flight_edits_kept", std::to_string(in_flight_seen));
}

}  // namespace
