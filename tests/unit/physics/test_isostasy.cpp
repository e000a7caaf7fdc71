// Isostatic depth and the inverse of V_im by GSL's Brent solver (the sphere's by Cardano).
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/root_find.hpp"
#include "liquefy/physics/isostasy.hpp"

using namespace liquefy::physics;

TEST(Isostasy, DepthForImmersedVolumeInvertsImmersedVolume) {
  for (const Shape& s : {Shape::sphere(0.02), Shape::disc(0.012), Shape::box(1.0, 2.0, 3.0)}) {
    const double V = volume(s), H = shape_height(s);
    for (double f : {1e-6, 0.01, 0.12, 0.5, 0.9, 0.9979, 1.0 - 1e-9}) {
      const double h = depth_for_immersed_volume(s, f * V);
      EXPECT_GE(h, 0.0);
      EXPECT_LE(h, H);
      EXPECT_NEAR(immersed_volume(s, h), f * V, 1e-12 * V) << shape_names.name(s.kind) << " f = " << f;
    }
    EXPECT_EQ(depth_for_immersed_volume(s, 0.0), 0.0);
    EXPECT_EQ(depth_for_immersed_volume(s, V), H);
  }
}

TEST(Isostasy, SphereCardanoRootMatchesBrentAtTheDoubleRootsToo) {
  // The cap depth is a cubic's root, in closed form; Brent on V_im is the reference. Near the
  // double roots (f -> 0: h ~ sqrt(f); f -> 1: 2r - h ~ sqrt(1 - f)) the root itself is as
  // sensitive as dh/dV = 1 / S(h): both are held to 1e-14 of the volume through that slope,
  // plus 4e-15 r (Brent's own tolerance is 1e-15 r), and the small depth to its own relative precision.
  const Shape s = Shape::sphere(0.7);
  const double V = volume(s), r = s.radius;
  for (double f : {1e-15, 1e-10, 1e-6, 1e-3, 0.07, 0.3, 0.5, 0.77, 0.999, 1 - 1e-6, 1 - 1e-10}) {
    const double target = f * V;
    const double h = depth_for_immersed_volume(s, target);
    const double brent =
        liquefy::find_root([&](double x) { return immersed_volume(s, x) - target; }, 0.0, 2.0 * r, 1e-15 * r);
    const double slope = 1.0 / std::max(waterline_area(s, h), 1e-300);
    EXPECT_NEAR(h, brent, 1e-14 * V * slope + 4e-15 * r) << "f = " << f;
    if (f < 1e-9) {
      EXPECT_NEAR(h, std::sqrt(target / (liquefy::pi * r)) * (1.0 + h / (6.0 * r)), 1e-9 * h) << "f = " << f;
    }
  }
}

TEST(Isostasy, BoxFloatsAtHeightTimesDensityRatio) {
  const Shape box = Shape::box(12.0, 20.0, 14.0);
  const auto h = isostatic_depth(box, 400.0, 1990.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(*h, 14.0 * 400.0 / 1990.0, 1e-13 * 14.0);
}

TEST(Isostasy, NoEquilibriumWhenDenserThanTheMedium) {
  EXPECT_FALSE(isostatic_depth(Shape::sphere(0.02), 1100.0, 1032.0));
  EXPECT_FALSE(isostatic_depth(Shape::sphere(0.02), 1032.0 * (1.0 + 2e-9), 1032.0));
}

TEST(Isostasy, NeutralBuoyancyFloatsFullyImmersed) {
  // Within a relative 1e-9 of rho_eff, either side, the equilibrium is the full height: not
  // "no equilibrium" (which would send it through the layer on rounding) and not a root
  // search on a target volume within rounding of V.
  for (const Shape& s : {Shape::sphere(0.02), Shape::disc(0.012), Shape::box(12.0, 20.0, 14.0)}) {
    for (double rel : {-9e-10, -1e-12, 0.0, 1e-12, 9e-10}) {
      const auto h = isostatic_depth(s, 1032.0 * (1.0 + rel), 1032.0);
      ASSERT_TRUE(h) << shape_names.name(s.kind) << " rel = " << rel;
      EXPECT_EQ(*h, shape_height(s)) << shape_names.name(s.kind) << " rel = " << rel;
    }
    // Just outside the band on the light side: a root below the top.
    const auto h = isostatic_depth(s, 1032.0 * (1.0 - 1e-6), 1032.0);
    ASSERT_TRUE(h);
    EXPECT_LT(*h, shape_height(s));
  }
  // The box keeps its waterline B L as it arrives at its top; round shapes close theirs.
  EXPECT_EQ(waterline_area_below(Shape::box(12.0, 20.0, 14.0), 14.0), 240.0);
  EXPECT_EQ(waterline_area_below(Shape::sphere(0.02), 0.04), 0.0);
  EXPECT_EQ(waterline_area_below(Shape::box(12.0, 20.0, 14.0), 14.5), 0.0);
  EXPECT_DOUBLE_EQ(waterline_area_below(Shape::sphere(0.02), 0.01), waterline_area(Shape::sphere(0.02), 0.01));
}

TEST(Isostasy, ChiIsOneAtStartZeroAtIsostasy) {
  const Shape s = Shape::sphere(0.02);
  const double v_inf = isostatic_volume(s, 1030.0, 1032.25);
  const double h0 = depth_for_immersed_volume(s, 0.12 * volume(s));
  const double v0 = immersed_volume(s, h0);
  EXPECT_NEAR(normalized_emerged_volume(s, v_inf, v0, h0), 1.0, 1e-14);
  EXPECT_NEAR(normalized_emerged_volume(s, v_inf, v0, *isostatic_depth(s, 1030.0, 1032.25)), 0.0, 1e-9);
  // Starting at isostasy there is nothing to emerge: chi is 0, not 0/0.
  EXPECT_EQ(normalized_emerged_volume(s, v_inf, v_inf, 0.03), 0.0);
}
