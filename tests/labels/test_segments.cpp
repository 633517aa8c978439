// Each edit as a pure function of (segments, edit), against hand-worked results.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/labels/segments.hpp"
#include "tests/labels/segment_kinds.hpp"

using namespace gd;

namespace {

using test::EX;
using test::OT;

TEST(Segments, FromButtonRuns) {
  std::vector<bool> b = {0, 1, 1, 0, 0, 1, 1, 1, 0, 1};
  Segments s = segments_from_button(b);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0], (Segment{OT, 1, 3}));
  EXPECT_EQ(s[1], (Segment{OT, 5, 8}));
  EXPECT_EQ(s[2], (Segment{OT, 9, 10}));
}

TEST(Segments, AddMergesOverlapsOfOneKindOnly) {
  Segments s = {{OT, 10, 20}, {EX, 30, 40}};
  s = apply_edit(s, LabelEdit::add({OT, 15, 25}), 100);
  s = apply_edit(s, LabelEdit::add({OT, 25, 28}), 100);  // touching: kept apart
  s = apply_edit(s, LabelEdit::add({EX, 12, 14}), 100);  // other kind: overlaps allowed
  Segments want = {{OT, 10, 25}, {EX, 12, 14}, {OT, 25, 28}, {EX, 30, 40}};
  EXPECT_EQ(s, want);
}

TEST(Segments, RangeIsChecked) {
  EXPECT_THROW(apply_edit({}, LabelEdit::add({OT, 5, 5}), 10), std::invalid_argument);
  EXPECT_THROW(apply_edit({}, LabelEdit::add({OT, 5, 11}), 10), std::invalid_argument);
  EXPECT_THROW(apply_edit({}, LabelEdit::add({OT, -1, 3}), 10), std::invalid_argument);
}

TEST(Segments, SetStartAndEndMergeWhenTheyReachANeighbour) {
  Segments s = {{OT, 10, 20}, {OT, 30, 40}};
  Segments a = apply_edit(s, LabelEdit::set_start({OT, 30, 40}, 25), 100);
  EXPECT_EQ(a, (Segments{{OT, 10, 20}, {OT, 25, 40}}));
  Segments b = apply_edit(s, LabelEdit::set_end({OT, 10, 20}, 35), 100);
  EXPECT_EQ(b, (Segments{{OT, 10, 40}}));
  EXPECT_THROW(apply_edit(s, LabelEdit::set_start({OT, 10, 20}, 20), 100), std::invalid_argument);
  EXPECT_THROW(apply_edit(s, LabelEdit::set_end({OT, 11, 20}, 25), 100), std::invalid_argument);  // no such segment
}

TEST(Segments, SplitMergeDeleteAndKind) {
  Segments s = {{OT, 10, 20}};
  s = apply_edit(s, LabelEdit::split({OT, 10, 20}, 14), 100);
  EXPECT_EQ(s, (Segments{{OT, 10, 14}, {OT, 14, 20}}));
  EXPECT_THROW(apply_edit(s, LabelEdit::split({OT, 10, 14}, 10), 100), std::invalid_argument);
  s = apply_edit(s, LabelEdit::set_kind({OT, 14, 20}, EX), 100);
  EXPECT_EQ(s, (Segments{{OT, 10, 14}, {EX, 14, 20}}));
  EXPECT_THROW(apply_edit(s, LabelEdit::merge({OT, 10, 14}, {EX, 14, 20}), 100), std::invalid_argument);
  s = apply_edit(s, LabelEdit::set_kind({EX, 14, 20}, OT), 100);
  s = apply_edit(s, LabelEdit::merge({OT, 10, 14}, {OT, 14, 20}), 100);
  EXPECT_EQ(s, (Segments{{OT, 10, 20}}));
  s = apply_edit(s, LabelEdit::add({OT, 50, 60}), 100);
  s = apply_edit(s, LabelEdit::merge({OT, 10, 20}, {OT, 50, 60}), 100);  // covers the gap
  EXPECT_EQ(s, (Segments{{OT, 10, 60}}));
  s = apply_edit(s, LabelEdit::remove({OT, 10, 60}), 100);
  EXPECT_TRUE(s.empty());
}

TEST(Segments, AnExcludeIsCutOutOfTheOvertakeUnderIt) {
  const Segments one = {{OT, 10, 50}};
  // Inside: the overtake keeps its parts before and after.
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(20, 30), 100), (Segments{{OT, 10, 20}, {EX, 20, 30}, {OT, 30, 50}}));
  // Over its start, over its end, and over all of it.
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(5, 15), 100), (Segments{{EX, 5, 15}, {OT, 15, 50}}));
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(45, 60), 100), (Segments{{OT, 10, 45}, {EX, 45, 60}}));
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(10, 50), 100), (Segments{{EX, 10, 50}}));
  // One frame at the overtake's first frame and at its last.
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(10, 11), 100), (Segments{{EX, 10, 11}, {OT, 11, 50}}));
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(49, 50), 100), (Segments{{OT, 10, 49}, {EX, 49, 50}}));
  // Touching the overtake: it is not changed. In a gap: only the exclude is added.
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(50, 55), 100), (Segments{{OT, 10, 50}, {EX, 50, 55}}));
  EXPECT_EQ(apply_edit(one, LabelEdit::exclude(60, 70), 100), (Segments{{OT, 10, 50}, {EX, 60, 70}}));
}

TEST(Segments, AnExcludeOverSeveralSegmentsCutsEachAndMergesWithExcludes) {
  const Segments s = {{OT, 10, 20}, {OT, 30, 40}, {EX, 45, 50}, {OT, 60, 70}};
  // 15..46: cuts the first overtake's tail, removes the second, merges with the exclude 45..49.
  EXPECT_EQ(apply_edit(s, LabelEdit::exclude(15, 47), 100), (Segments{{OT, 10, 15}, {EX, 15, 50}, {OT, 60, 70}}));
  // Inside an exclude already: nothing changes (the store refuses such an edit).
  EXPECT_EQ(apply_edit(s, LabelEdit::exclude(46, 48), 100), s);
  // Into an overtake that was split: both parts are cut.
  Segments split = apply_edit({{OT, 10, 50}}, LabelEdit::split({OT, 10, 50}, 30), 100);
  EXPECT_EQ(split, (Segments{{OT, 10, 30}, {OT, 30, 50}}));
  EXPECT_EQ(apply_edit(split, LabelEdit::exclude(25, 35), 100), (Segments{{OT, 10, 25}, {EX, 25, 35}, {OT, 35, 50}}));
}

TEST(Segments, AnExcludeOutsideTheDriveOrOfTheWrongKindIsRefused) {
  EXPECT_THROW(apply_edit({}, LabelEdit::exclude(5, 5), 10), std::invalid_argument);
  EXPECT_THROW(apply_edit({}, LabelEdit::exclude(5, 11), 10), std::invalid_argument);
  EXPECT_THROW(apply_edit({}, LabelEdit::exclude(-1, 3), 10), std::invalid_argument);
  EXPECT_THROW(LabelEdit::from_json({{"op", "exclude"}, {"target", {{"kind", "overtake"}, {"start", 1}, {"end", 2}}}}),
               std::invalid_argument);
  EXPECT_EQ(LabelEdit::exclude(20, 30).describe(), "exclude 20-29");
}

TEST(Segments, EditsRoundTripThroughJson) {
  std::vector<LabelEdit> edits = {LabelEdit::add({OT, 1, 5}),
                                  LabelEdit::remove({EX, 2, 3}),
                                  LabelEdit::set_start({OT, 1, 5}, 2),
                                  LabelEdit::set_end({OT, 1, 5}, 9),
                                  LabelEdit::split({OT, 1, 5}, 3),
                                  LabelEdit::merge({OT, 1, 3}, {OT, 3, 5}),
                                  LabelEdit::set_kind({OT, 1, 5}, EX),
                                  LabelEdit::restore({{EX, 0, 4}}, "undo"),
                                  LabelEdit::exclude(2, 4)};
  Segments base = {{OT, 1, 5}, {EX, 2, 3}, {OT, 1, 3}, {OT, 3, 5}};
  for (const auto& e : edits) {
    LabelEdit back = LabelEdit::from_json(nlohmann::json::parse(e.to_json().dump()));
    EXPECT_EQ(back.to_json(), e.to_json());
  }
  EXPECT_THROW(LabelEdit::from_json({{"op", "fly"}}), std::invalid_argument);
  EXPECT_THROW(LabelEdit::from_json({{"op", "add"}, {"target", {{"kind", "x"}, {"start", 1}, {"end", 2}}}}),
               std::invalid_argument);
}

TEST(Segments, SegmentAtPrefersTheShortest) {
  Segments s = {{OT, 0, 50}, {EX, 10, 20}};
  EXPECT_EQ(segment_at(s, 15)->kind, EX);
  EXPECT_EQ(segment_at(s, 15, OT)->kind, OT);
  EXPECT_FALSE(segment_at(s, 60));
  EXPECT_TRUE(in_segment(s, 49, OT));
  EXPECT_FALSE(in_segment(s, 50, OT));
}

}  // namespace
