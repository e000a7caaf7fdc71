// Shapes: V_im at the ends and the middle, S = dV_im/dh, behaviour outside the shape.
#include <gtest/gtest.h>

#include <vector>

#include "liquefy/physics/shape.hpp"

using namespace liquefy::physics;

namespace {

std::vector<Shape> all_shapes() { return {Shape::sphere(0.02), Shape::disc(0.012), Shape::box(12.0, 20.0, 14.0)}; }

}  // namespace

TEST(Shape, ImmersedVolumeIsZeroHalfAndFullAtBottomMiddleTop) {
  for (const auto& s : all_shapes()) {
    const double H = shape_height(s), V = volume(s);
    EXPECT_EQ(immersed_volume(s, 0.0), 0.0);
    // Each shape is symmetric about its mid-height, so half its height holds half its volume.
    EXPECT_NEAR(immersed_volume(s, 0.5 * H), 0.5 * V, 1e-14 * V) << shape_names.name(s.kind);
    EXPECT_DOUBLE_EQ(immersed_volume(s, H), V);
  }
}

TEST(Shape, VolumesMatchTheirFormulas) {
  EXPECT_DOUBLE_EQ(volume(Shape::sphere(2.0)), 4.0 / 3.0 * liquefy::pi * 8.0);
  EXPECT_DOUBLE_EQ(volume(Shape::disc(2.0)), liquefy::pi * 4.0);
  EXPECT_DOUBLE_EQ(volume(Shape::box(2.0, 3.0, 4.0)), 24.0);
}

TEST(Shape, WaterlineAreaIsTheDerivativeOfImmersedVolume) {
  for (const auto& s : all_shapes()) {
    const double H = shape_height(s);
    // Central differences: error ~ delta^2 V''' / 6, about 1e-10 relative for delta = 1e-5 H.
    const double delta = 1e-5 * H;
    for (double f : {0.05, 0.2, 0.37, 0.5, 0.71, 0.9, 0.97}) {
      const double h = f * H;
      const double fd = (immersed_volume(s, h + delta) - immersed_volume(s, h - delta)) / (2 * delta);
      EXPECT_NEAR(waterline_area(s, h), fd, 1e-8 * max_waterline_area(s))
          << shape_names.name(s.kind) << " at h/H = " << f;
    }
  }
}

TEST(Shape, OutsideTheShapeNothingChanges) {
  for (const auto& s : all_shapes()) {
    const double H = shape_height(s);
    EXPECT_EQ(immersed_volume(s, -0.1 * H), 0.0);
    EXPECT_EQ(immersed_volume(s, 1.5 * H), volume(s));
    EXPECT_EQ(waterline_area(s, -0.1 * H), 0.0);
    EXPECT_EQ(waterline_area(s, 1.5 * H), 0.0);
  }
}

TEST(Shape, LargestWaterlineAreaIsTheMidHeightSection) {
  for (const auto& s : all_shapes())
    EXPECT_NEAR(max_waterline_area(s), waterline_area(s, 0.5 * shape_height(s)), 1e-14 * max_waterline_area(s));
}
