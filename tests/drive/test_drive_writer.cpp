#include <gtest/gtest.h>
#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/drive/drive_writer.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

TEST(DriveWriter, RoundTripKeepsEveryValue) {
  test::TempDir tmp;
  DriveMeta m;
  m.name = "rt";
  m.track = "T9";
  m.source = "unit test";
  m.fps = 20;
  m.width = 16;
  m.height = 8;
  m.frames = FrameKind::png;
  m.gaze = GazeInfo{60, "tracker", "synthetic"};
  m.extra["note"] = "kept";
  std::vector<FrameRow> rows;
  {
    DriveWriter w(tmp / "rt", m);
    for (int i = 0; i < 5; ++i) {
      FrameRow r{i * 0.05 + 1e-9, -3.25 + i * 0.1, 27.5, i == 2, i == 4};
      rows.push_back(r);
      cv::Mat img(8, 16, CV_8UC1, cv::Scalar(i * 40));
      w.add_frame(r, img);
    }
    w.set_gaze({{0.0, 0.25f, 0.75f, true}, {1.0 / 60, NAN, NAN, false}, {2.0 / 60, 0.1f, 0.2f, true}});
    w.finish();
  }
  Problems p;
  Drive d = Drive::open(tmp / "rt", p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_EQ(d.meta().name, "rt");
  EXPECT_EQ(d.meta().track, "T9");
  EXPECT_EQ(d.meta().source, "unit test");
  EXPECT_EQ(d.meta().frame_count, 5);
  ASSERT_TRUE(d.meta().gaze);
  EXPECT_EQ(d.meta().gaze->pairing, "synthetic");
  EXPECT_EQ(d.meta().extra["note"], "kept");
  ASSERT_EQ(d.frame_count(), 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(d.frames()[i].t, rows[i].t);  // exact: shortest round-trip formatting
    EXPECT_EQ(d.frames()[i].steering, rows[i].steering);
    EXPECT_EQ(d.frames()[i].overtake_button, rows[i].overtake_button);
    EXPECT_EQ(d.frames()[i].recovery, rows[i].recovery);
    EXPECT_EQ((*d.image(i)).at<uchar>(3, 3), i * 40);
  }
  ASSERT_EQ(d.gaze().size(), 3u);
  EXPECT_FLOAT_EQ(d.gaze()[0].x, 0.25f);
  EXPECT_FALSE(d.gaze()[1].valid);
  EXPECT_FLOAT_EQ(d.gaze()[2].y, 0.2f);
}

TEST(DriveWriter, RefusesNonEmptyFolderWithoutForce) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  DriveMeta m;
  m.width = 4;
  m.height = 4;
  EXPECT_THROW(DriveWriter(tmp / "d", m, false), InputError);
  EXPECT_NO_THROW(DriveWriter(tmp / "d", m, true));
  EXPECT_FALSE(fs::exists(tmp / "d" / "frames.csv"));  // force cleared the old drive files
}

// --force replaces a drive's files but never its labels, nor a drive an editor holds: both are
// refused before anything is removed.
TEST(DriveWriter, ForceNeverDeletesLabelsNorALockedDrive) {
  test::TempDir tmp;
  DriveMeta m;
  m.width = 4;
  m.height = 4;
  for (const char* labels : {"labels.json", "labels.journal"}) {
    fixture::write_fixture_drive(tmp / labels);
    test::write_text(tmp / labels / labels, "{}");
    try {
      DriveWriter(tmp / labels, m, true);
      ADD_FAILURE() << labels << " was not protected";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("holds a drive with labels, which --force would delete"), std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(fs::exists(tmp / labels / labels));
    EXPECT_TRUE(fs::exists(tmp / labels / "frames.csv"));  // nothing removed
  }
  // An empty journal (a TUI opened and quit) holds no edit.
  fixture::write_fixture_drive(tmp / "empty");
  test::write_text(tmp / "empty" / "labels.journal", "");
  EXPECT_NO_THROW(DriveWriter(tmp / "empty", m, true));
  // A FIFO in place of the journal counts as labels: never opened, never deleted.
  fixture::write_fixture_drive(tmp / "fifo");
  ASSERT_EQ(::mkfifo((tmp / "fifo" / "labels.journal").c_str(), 0600), 0);
  EXPECT_THROW(DriveWriter(tmp / "fifo", m, true), InputError);
  // A drive open in an editor (its lock held) is refused, naming the holder.
  fixture::write_fixture_drive(tmp / "open");
  DriveLock editor = DriveLock::acquire(tmp / "open");
  try {
    DriveWriter(tmp / "open", m, true);
    ADD_FAILURE() << "a locked drive was replaced";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is being edited by another gazedrop (pid"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(tmp / "open" / "frames.csv"));
  editor.release();
  EXPECT_NO_THROW(DriveWriter(tmp / "open", m, true));
}

TEST(DriveWriter, SameInputGivesSameBytes) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "a");
  fixture::write_fixture_drive(tmp / "b");
  for (const char* f : {"frames.csv", "gaze.csv", "frames/000003.png"})
    EXPECT_EQ(test::read_text(tmp / "a" / f), test::read_text(tmp / "b" / f)) << f;
}
