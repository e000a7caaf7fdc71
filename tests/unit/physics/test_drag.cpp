// The drag law's scale rule: the paper's C on an intruder far from the paper's is flagged.
#include <gtest/gtest.h>

#include "liquefy/physics/drag.hpp"

using namespace liquefy::physics;

// The note fires only for the paper's C (the default) and only outside 2.4 mm .. 0.4 m: the
// lab sphere (40 mm) and the DEM disc (24 mm) are inside, a 20 m building and a 1 mm bead
// are not, and any other C (a calibration, the scene's own) is never flagged by this rule.
TEST(Drag, ScaleNoteOnlyForThePapersConstantOutsideItsScale) {
  const DragLaw paper;
  EXPECT_EQ(paper.constant, paper_drag_constant);
  EXPECT_FALSE(drag_scale_note(paper, Shape::sphere(0.02)));
  EXPECT_FALSE(drag_scale_note(paper, Shape::disc(0.012)));
  const auto building = drag_scale_note(paper, Shape::box(12.0, 20.0, 14.0));
  ASSERT_TRUE(building);
  EXPECT_NE(building->find("20 m across"), std::string::npos) << *building;  // max(B, L, H)
  EXPECT_TRUE(drag_scale_note(paper, Shape::sphere(0.0005)));
  DragLaw own;
  own.constant = 2.0;
  EXPECT_FALSE(drag_scale_note(own, Shape::box(12.0, 20.0, 14.0)));
  EXPECT_DOUBLE_EQ(intruder_size(Shape::box(12.0, 20.0, 14.0)), 20.0);
  EXPECT_DOUBLE_EQ(intruder_size(Shape::sphere(0.02)), 0.04);
}
