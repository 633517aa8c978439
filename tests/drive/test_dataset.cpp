#include <gtest/gtest.h>

#include "core/drive/dataset.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;

TEST(Dataset, ListsDrivesSortedAndSplitsByTrack) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 5;
  o.track = "T3";
  fixture::write_fixture_drive(tmp / "T3_01", o);
  o.track = "T1";
  fixture::write_fixture_drive(tmp / "T1_01", o);
  DatasetMeta m;
  m.has_file = true;
  m.seen = {"T1"};
  m.unseen = {"T3"};
  m.model = "models/a.gdm";
  write_dataset_json(tmp.path(), m);
  Problems p;
  Dataset ds = Dataset::open(tmp.path(), p);
  ASSERT_EQ(ds.drive_dirs().size(), 2u);
  EXPECT_EQ(ds.drive_dirs()[0].filename(), "T1_01");
  EXPECT_EQ(ds.split_of("T1"), TrackSplit::seen);
  EXPECT_EQ(ds.split_of("T3"), TrackSplit::unseen);
  EXPECT_EQ(*ds.model_path(), tmp.path() / "models/a.gdm");
  EXPECT_FALSE(ds.gaze_model_path());
  EXPECT_TRUE(is_dataset_folder(tmp.path()));
  EXPECT_TRUE(is_drive_folder(tmp / "T1_01"));
  EXPECT_EQ(*dataset_of_drive(tmp / "T1_01"), std::filesystem::absolute(tmp.path()).lexically_normal());
}

TEST(Dataset, WithoutDatasetJsonEveryDriveIsSeen) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 3;
  o.track = "T5";
  fixture::write_fixture_drive(tmp / "x", o);
  Problems p;
  Dataset ds = Dataset::open(tmp.path(), p);
  EXPECT_EQ(ds.split_of("T5"), TrackSplit::seen);
}

TEST(Dataset, BadDatasetJsonIsRefusedWithField) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "x");
  test::write_text(tmp / "dataset.json", "{\n  \"format\": \"gazedrop-dataset/1\",\n  \"seen\": \"T1\"\n}\n");
  Problems p;
  try {
    Dataset::open(tmp.path(), p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dataset.json:3: seen: expected an array of track names, found a string"),
              std::string::npos)
        << e.what();
  }
}

TEST(Dataset, CurrentModelAndItsHistory) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 3;
  o.track = "T1";
  fixture::write_fixture_drive(tmp / "T1_01", o);
  DatasetMeta m;
  m.has_file = true;
  m.seen = {"T1"};
  m.model = "models/a.gdm";
  m.extra["note"] = "kept";
  write_dataset_json(tmp.path(), m);
  EXPECT_FALSE(revert_dataset_model(tmp.path()));  // no history yet: nothing changes
  set_dataset_model(tmp.path(), tmp.path() / "models" / "retrained-1.gdm", true);
  set_dataset_model(tmp.path(), tmp.path() / "models" / "retrained-2.gdm", true);
  Problems p;
  DatasetMeta now = Dataset::open(tmp.path(), p).meta();
  EXPECT_EQ(now.model, "models/retrained-2.gdm");
  EXPECT_EQ(now.extra["model_history"], nlohmann::json::array({"models/a.gdm", "models/retrained-1.gdm"}));
  EXPECT_EQ(now.extra["note"], "kept");
  EXPECT_EQ(revert_dataset_model(tmp.path()), "models/retrained-1.gdm");
  EXPECT_EQ(revert_dataset_model(tmp.path()), "models/a.gdm");
  now = Dataset::open(tmp.path(), p).meta();
  EXPECT_EQ(now.model, "models/a.gdm");
  EXPECT_FALSE(now.extra.contains("model_history"));  // an empty history leaves no trace
}
