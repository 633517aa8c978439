// The label store on disk: derived labels before the first save, journal replay by generation,
// undo/redo across a reopen, torn tails, and the edit lock.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/labels/label_store.hpp"
#include "tests/labels/segment_kinds.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::EX;
using test::OT;
const std::vector<bool> kButton = [] {
  std::vector<bool> b(100, false);
  for (int i = 20; i < 30; ++i) b[i] = true;
  return b;
}();

LabelStore open_edit(const fs::path& d, Problems& p) { return LabelStore::open(d, 100, kButton, true, p); }
LabelStore open_read(const fs::path& d, Problems& p) { return LabelStore::open(d, 100, kButton, false, p); }

TEST(LabelStore, OpeningWritesNothingAndDerivesFromTheButton) {
  test::TempDir d;
  Problems p;
  LabelStore ro = open_read(d.path(), p);
  EXPECT_EQ(ro.segments(), (Segments{{OT, 20, 30}}));
  EXPECT_TRUE(ro.from_button());
  EXPECT_TRUE(fs::is_empty(d.path()));
  LabelStore s = open_edit(d.path(), p);
  EXPECT_FALSE(fs::exists(d / "labels.json"));
  EXPECT_FALSE(fs::exists(d / "labels.journal"));
}

// A journal that is no file (a FIFO would block the reader, a link to /dev/zero feed it for ever) is
// refused at once, naming it, by readers and editors alike.
TEST(LabelStore, AJournalThatIsNoFileIsRefusedNamingIt) {
  for (bool fifo : {true, false}) {
    test::TempDir d;
    if (fifo)
      ASSERT_EQ(::mkfifo((d / "labels.journal").c_str(), 0600), 0);
    else
      fs::create_symlink("/dev/zero", d / "labels.journal");
    for (bool edit : {false, true}) {
      Problems p;
      try {
        LabelStore::open(d.path(), 100, kButton, edit, p);
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("labels.journal: expected the labels' journal, a regular file"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find(fifo ? "a FIFO" : "a device"), std::string::npos) << e.what();
      }
    }
  }
}

TEST(LabelStore, EditIsInTheJournalBeforeItIsVisibleAndReplaysOnReopen) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
    EXPECT_TRUE(s.dirty());
    EXPECT_NE(test::read_text(d / "labels.journal").find("\"exclude\""), std::string::npos);
  }  // closed without saving, like a crash
  LabelStore r = open_read(d.path(), p);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}, {EX, 50, 60}}));
  EXPECT_EQ(r.unsaved_edits(), 1);
  EXPECT_TRUE(p.empty()) << p.str();
}

TEST(LabelStore, UndoneBackToTheSavedSegmentsIsNothingToSave) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
    s.undo();
    EXPECT_FALSE(s.dirty());  // as the button left them
    EXPECT_EQ(s.unsaved_edits(), 0);
    s.redo();
    EXPECT_TRUE(s.dirty());
    EXPECT_EQ(s.unsaved_edits(), 1);  // add, undo, redo: three journal entries, one net edit
    s.save();
    s.apply(LabelEdit::set_end({EX, 50, 60}, 70));
    s.undo();
    EXPECT_FALSE(s.dirty());  // as labels.json holds them
  }
  LabelStore r = open_read(d.path(), p);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}, {EX, 50, 60}}));  // the journal replays to the same
  EXPECT_EQ(r.unsaved_edits(), 0);
  EXPECT_TRUE(p.empty()) << p.str();
}

TEST(LabelStore, SaveStartsANewGenerationAndTheOldJournalIsNotReplayedTwice) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
    s.save();
    EXPECT_EQ(s.generation(), 1);
    EXPECT_FALSE(s.dirty());
    s.apply(LabelEdit::set_end({EX, 50, 60}, 70));
  }
  auto json = nlohmann::json::parse(test::read_text(d / "labels.json"));
  EXPECT_EQ(json["generation"], 1);
  EXPECT_EQ(json["format"], "gazedrop-labels/1");
  LabelStore r = open_read(d.path(), p);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}, {EX, 50, 70}}));
  EXPECT_EQ(r.edit_count(), 2);
}

TEST(LabelStore, CrashBetweenRenameAndNewJournalReplaysNothingTwice) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::split({OT, 20, 30}, 25));  // not idempotent if replayed onto the saved state
  }
  std::string journal_gen0 = test::read_text(d / "labels.journal");
  {
    LabelStore s = open_edit(d.path(), p);
    s.save();
  }
  // Simulate the crash: labels.json is generation 1, but the journal of generation 0 is still there.
  test::write_text(d / "labels.journal", journal_gen0);
  Problems q;
  LabelStore r = open_read(d.path(), q);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 25}, {OT, 25, 30}}));
  EXPECT_EQ(r.edit_count(), 1);
  EXPECT_EQ(r.unsaved_edits(), 0);
}

TEST(LabelStore, JournalOfAnUnknownGenerationIsKeptAsideNotReplayed) {
  test::TempDir d;
  test::write_text(d / "labels.journal",
                   "{\"format\":\"gazedrop-journal/1\",\"generation\":7}\n"
                   "{\"seq\":1,\"op\":\"add\",\"target\":{\"kind\":\"exclude\",\"start\":1,\"end\":2}}\n");
  Problems p;
  LabelStore s = open_edit(d.path(), p);
  EXPECT_EQ(s.segments(), (Segments{{OT, 20, 30}}));
  EXPECT_NE(p.str().find("expected generation 0 (labels.json), found 7"), std::string::npos) << p.str();
  EXPECT_TRUE(fs::exists(d / "labels.journal.orphan"));
}

TEST(LabelStore, AJournalSetAsideNeverReplacesAnEarlierOrphan) {
  test::TempDir d;
  test::write_text(d / "labels.journal.orphan", "kept from before\n");
  test::write_text(d / "labels.journal",
                   "not a header\n"
                   "{\"seq\":1,\"op\":\"add\",\"target\":{\"kind\":\"exclude\",\"start\":1,\"end\":2}}\n");
  {
    Problems p;
    LabelStore s = open_edit(d.path(), p);
    EXPECT_NE(p.str().find("kept as labels.journal.orphan-2"), std::string::npos) << p.str();
  }
  EXPECT_EQ(test::read_text(d / "labels.journal.orphan"), "kept from before\n");
  EXPECT_NE(test::read_text(d / "labels.journal.orphan-2").find("not a header"), std::string::npos);
  test::write_text(d / "labels.journal", "{\"format\":\"gazedrop-journal/1\",\"generation\":9}\n");
  {
    Problems p;
    LabelStore s = open_edit(d.path(), p);
  }
  EXPECT_TRUE(fs::exists(d / "labels.journal.orphan-3"));
  EXPECT_NE(test::read_text(d / "labels.journal.orphan-2").find("not a header"), std::string::npos);
}

// Found with the labels_journal fuzz harness: a header whose "format" is not a string threw nlohmann's
// type_error out of the reader, and a seq of 2^63 - 1 overflowed (seq + 1).
TEST(LabelStore, JournalWithAForeignHeaderOrAHugeSeqIsReportedNotACrash) {
  test::TempDir d;
  test::write_text(d / "labels.journal", "{\"format\":5,\"generation\":0}\n");
  Problems p;
  EXPECT_EQ(open_read(d.path(), p).segments(), (Segments{{OT, 20, 30}}));
  EXPECT_NE(p.str().find("labels.journal:1: header: warning: expected {\"format\": \"gazedrop-journal/1\""),
            std::string::npos)
      << p.str();
  test::write_text(
      d / "labels.journal",
      "{\"format\":\"gazedrop-journal/1\",\"generation\":0}\n"
      "{\"seq\":9223372036854775807,\"op\":\"add\",\"target\":{\"kind\":\"exclude\",\"start\":1,\"end\":2}}\n");
  Problems q;
  EXPECT_EQ(open_read(d.path(), q).segments(), (Segments{{OT, 20, 30}}));
  EXPECT_NE(q.str().find("seq: expected at most 1000000000000000, found 9223372036854775807"), std::string::npos)
      << q.str();
}

TEST(LabelStore, UndoRedoAndTheirReplay) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
    s.apply(LabelEdit::add({EX, 70, 80}));
    EXPECT_EQ(s.undo(), "add exclude 70-79");
    EXPECT_EQ(s.segments(), (Segments{{OT, 20, 30}, {EX, 50, 60}}));
    EXPECT_EQ(s.redo(), "add exclude 70-79");
    EXPECT_EQ(s.undo(), "add exclude 70-79");
    EXPECT_EQ(s.undo(), "add exclude 50-59");
    EXPECT_EQ(s.undo(), "");
    EXPECT_TRUE(s.can_redo());
  }
  LabelStore s = open_edit(d.path(), p);
  EXPECT_EQ(s.segments(), (Segments{{OT, 20, 30}}));
  EXPECT_TRUE(s.can_redo());  // the history came back with the journal
  s.redo();
  EXPECT_EQ(s.segments(), (Segments{{OT, 20, 30}, {EX, 50, 60}}));
  s.apply(LabelEdit::remove({OT, 20, 30}));
  EXPECT_FALSE(s.can_redo());  // a new edit drops the redo branch
}

TEST(LabelStore, TheUnsavedCounterCountsNetEdits) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    for (long a : {50L, 60L, 70L}) s.apply(LabelEdit::add({EX, a, a + 5}));
    EXPECT_EQ(s.unsaved_edits(), 3);
    for (int i = 0; i < 3; ++i) s.undo();
    EXPECT_EQ(s.unsaved_edits(), 0);
    for (int i = 0; i < 3; ++i) s.redo();
    EXPECT_EQ(s.unsaved_edits(), 3);  // 9 journal entries, 3 edits
    s.undo();
    EXPECT_EQ(s.unsaved_edits(), 2);
  }
  {
    // Reopened: the same count from the replayed journal, and the replay is counted.
    LabelStore s = open_edit(d.path(), p);
    EXPECT_EQ(s.replayed_edits(), 10);
    EXPECT_EQ(s.unsaved_edits(), 2);
    s.redo();
    s.save();
    EXPECT_EQ(s.unsaved_edits(), 0);
    // Two undone past the save, then a new edit cuts the saved state off the redo branch: from
    // here back to the saved segments is the new edit and the two undone ones.
    s.undo();
    s.undo();
    EXPECT_EQ(s.unsaved_edits(), 2);
    s.apply(LabelEdit::add({EX, 90, 95}));
    EXPECT_EQ(s.unsaved_edits(), 3);
    s.undo();
    EXPECT_EQ(s.unsaved_edits(), 2);
    s.undo();
    EXPECT_EQ(s.unsaved_edits(), 3);  // the first edit undone too: three adds from the saved segments
    s.redo();
    s.redo();
    EXPECT_EQ(s.unsaved_edits(), 3);
  }
  // The journal since the save starts with two undos of edits saved before it: replayed, they
  // become history below its start, so the count is the same as in the session.
  LabelStore r = open_read(d.path(), p);
  EXPECT_EQ(r.replayed_edits(), 7);  // 2 undos, an add, 2 undos, 2 redos since the save
  EXPECT_EQ(r.unsaved_edits(), 3);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}, {EX, 50, 55}, {EX, 90, 95}}));
}

// An exclude cut out of an overtake and a split are journaled like every edit: a store closed
// without saving (a kill) replays them, and their undo comes back with the journal.
TEST(LabelStore, ExcludeCutAndSplitReplayOnReopen) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::exclude(22, 25));
    EXPECT_EQ(s.segments(), (Segments{{OT, 20, 22}, {EX, 22, 25}, {OT, 25, 30}}));
    s.apply(LabelEdit::split({OT, 25, 30}, 27));
    const std::string journal = test::read_text(d / "labels.journal");
    EXPECT_NE(journal.find("\"op\":\"exclude\""), std::string::npos) << journal;
    EXPECT_NE(journal.find("\"op\":\"split\""), std::string::npos) << journal;
  }  // closed without saving, like a kill
  LabelStore s = open_edit(d.path(), p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_EQ(s.segments(), (Segments{{OT, 20, 22}, {EX, 22, 25}, {OT, 25, 27}, {OT, 27, 30}}));
  EXPECT_EQ(s.replayed_edits(), 2);
  EXPECT_EQ(s.unsaved_edits(), 2);
  EXPECT_EQ(s.undo(), "split overtake 25-29 at 27");
  EXPECT_EQ(s.undo(), "exclude 22-24");
  EXPECT_EQ(s.segments(), (Segments{{OT, 20, 30}}));  // one undo gives the overtake back whole
  EXPECT_EQ(s.unsaved_edits(), 0);
  s.redo();
  s.save();
  auto json = nlohmann::json::parse(test::read_text(d / "labels.json"));
  EXPECT_EQ(json["segments"].size(), 3u);
  EXPECT_EQ(json["segments"][1], (nlohmann::json{{"kind", "exclude"}, {"start", 22}, {"end", 25}}));
}

TEST(LabelStore, UndoAfterSaveIsJournaledIntoTheNewGeneration) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
    s.save();
    s.undo();
  }
  LabelStore r = open_read(d.path(), p);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}}));
}

TEST(LabelStore, TornTailIsIgnoredAndCutBeforeTheNextAppend) {
  test::TempDir d;
  Problems p;
  {
    LabelStore s = open_edit(d.path(), p);
    s.apply(LabelEdit::add({EX, 50, 60}));
  }
  {
    std::string j = test::read_text(d / "labels.journal");
    test::write_text(d / "labels.journal", j + "{\"seq\":2,\"op\":\"add\",\"tar");  // an interrupted write
  }
  {
    LabelStore s = open_edit(d.path(), p);
    EXPECT_EQ(s.segments().size(), 2u);
    s.apply(LabelEdit::add({EX, 70, 80}));
  }
  Problems q;
  LabelStore r = open_read(d.path(), q);
  EXPECT_EQ(r.segments(), (Segments{{OT, 20, 30}, {EX, 50, 60}, {EX, 70, 80}}));
  EXPECT_FALSE(q.has_errors());
  EXPECT_EQ(q.warning_count(), 0u) << q.str();
}

TEST(LabelStore, BrokenLabelsJsonIsRefusedAndLeftAlone) {
  test::TempDir d;
  test::write_text(d / "labels.json",
                   "{\"format\":\"gazedrop-labels/"
                   "1\",\"generation\":1,\n\"segments\":[{\"kind\":\"overtake\",\"start\":5,\"end\":500}]}");
  Problems p;
  try {
    open_edit(d.path(), p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("labels.json:2: segments[0]: expected start < end within 0..100"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(test::read_text(d / "labels.json").find("500"), std::string::npos);
}

TEST(LabelStore, SecondEditorIsToldTheHoldersPid) {
  test::TempDir d;
  Problems p;
  LabelStore first = open_edit(d.path(), p);
  try {
    open_edit(d.path(), p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("being edited by another gazedrop (pid " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(open_read(d.path(), p));  // readers do not need the lock
}

TEST(LabelStore, LockOfAKilledProcessBlocksNobody) {
  test::TempDir d;
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  pid_t child = ::fork();
  if (child == 0) {
    Problems p;
    LabelStore s = open_edit(d.path(), p);
    char c = 1;
    if (::write(ready[1], &c, 1) != 1) _exit(3);
    ::pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  Problems p;
  EXPECT_THROW(open_edit(d.path(), p), InputError);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_NO_THROW(open_edit(d.path(), p));
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace

// A corrupt middle line of labels.journal: the later valid edits were not replayed, the next save
// dropped them and nothing said so. Now the journal is read past the bad line, every later edit that
// still applies is replayed in order, the store says what happened (journal_warning, a warning with
// the line), and an editor keeps the original as labels.journal.corrupt-N before rewriting it.
TEST(LabelStore, CorruptMiddleLineIsReportedKeptAndLaterEditsReplayed) {
  test::TempDir d;
  const fs::path hostile = fs::path(GAZEDROP_TESTDATA) / "labels" / "corrupt_middle.journal";
  const std::string original = test::read_text(hostile);
  fs::copy_file(hostile, d / "labels.journal");
  const Segments expected{{OT, 20, 35}, {EX, 50, 60}, {EX, 80, 90}};
  {
    Problems p;
    LabelStore ro = open_read(d.path(), p);
    EXPECT_EQ(ro.segments(), expected);
    EXPECT_NE(p.str().find("labels.journal:3: warning: expected valid JSON"), std::string::npos) << p.str();
    EXPECT_NE(p.str().find("labels.journal:6: seq 5: warning: edit not replayed"), std::string::npos) << p.str();
    EXPECT_NE(
        ro.journal_warning().find(
            "1 unreadable line (3): those edits are lost; 3 other edits replayed, 1 that no longer apply skipped"),
        std::string::npos)
        << ro.journal_warning();
    EXPECT_EQ(test::read_text(d / "labels.journal"), original);  // read-only writes nothing
    EXPECT_FALSE(fs::exists(d / "labels.journal.corrupt-1"));
  }
  {
    Problems p;
    LabelStore s = open_edit(d.path(), p);
    EXPECT_EQ(s.segments(), expected);
    EXPECT_NE(s.journal_warning().find("the original is kept as labels.journal.corrupt-1"), std::string::npos)
        << s.journal_warning();
    EXPECT_EQ(test::read_text(d / "labels.journal.corrupt-1"), original);
    EXPECT_TRUE(s.dirty());
    s.apply(LabelEdit::add({EX, 92, 95}));
  }
  {
    Problems p;
    LabelStore s = open_edit(d.path(), p);  // the rewritten journal replays cleanly, with the new edit
    EXPECT_TRUE(p.empty()) << p.str();
    EXPECT_EQ(s.segments(), (Segments{{OT, 20, 35}, {EX, 50, 60}, {EX, 80, 90}, {EX, 92, 95}}));
    s.save();
  }
  Problems p;
  EXPECT_EQ(open_read(d.path(), p).segments(), (Segments{{OT, 20, 35}, {EX, 50, 60}, {EX, 80, 90}, {EX, 92, 95}}));
  // A second corrupt journal never replaces the first copy.
  test::write_text(d / "labels.journal", "{\"format\":\"gazedrop-journal/1\",\"generation\":1}\nnot json\n");
  Problems q;
  LabelStore again = open_edit(d.path(), q);
  EXPECT_EQ(test::read_text(d / "labels.journal.corrupt-1"), original);
  EXPECT_TRUE(fs::exists(d / "labels.journal.corrupt-2"));
}
