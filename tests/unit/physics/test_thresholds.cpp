// Thresholds and regime classification (eqs. pipj, pbpk, threshold, thresholddry).
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/thresholds.hpp"

using namespace liquefy::physics;

namespace {

Medium saturated_medium() { return Medium{1050.0, 1000.0, 0.355, 0.48, true, {}}; }

}  // namespace

TEST(Thresholds, EmergedIntruderHasGelAtMu) {
  const auto t = compute_thresholds(saturated_medium(), Shape::sphere(0.02), 1030.0, 0.0);
  EXPECT_DOUBLE_EQ(t.gamma_gel, 0.48);
  EXPECT_DOUBLE_EQ(t.gamma_gel_immersed, t.gamma_gel);  // h0 = 0: nothing buoyed
}

TEST(Thresholds, ClassifyFollowsTheBoundaries) {
  const auto t = compute_thresholds(saturated_medium(), Shape::sphere(0.02), 1030.0, 0.0);
  EXPECT_EQ(classify(0.5 * t.gamma_hl, t), Regime::rigid);
  EXPECT_EQ(classify(t.gamma_hl, t), Regime::hl);  // the boundary itself yields
  EXPECT_EQ(classify(0.5 * (t.gamma_hl + t.gamma_gel_immersed), t), Regime::hl);
  EXPECT_EQ(classify(t.gamma_gel_immersed, t), Regime::gel);
  EXPECT_EQ(classify(2.0, t), Regime::gel);
}

TEST(Thresholds, DryMediumHasNoHlBand) {
  Medium dry = saturated_medium();
  dry.saturated = false;
  const auto t = compute_thresholds(dry, Shape::sphere(0.02), 1030.0, 0.01);
  EXPECT_DOUBLE_EQ(t.gamma_hl, dry.friction);
  EXPECT_DOUBLE_EQ(t.gamma_gel_immersed, dry.friction);
  EXPECT_DOUBLE_EQ(t.rho_eff, (1.0 - dry.porosity) * dry.grain_density);
  for (double g : {0.1, 0.3, 0.47}) EXPECT_EQ(classify(g, t), Regime::rigid);
  for (double g : {0.48, 0.6}) EXPECT_EQ(classify(g, t), Regime::gel);
}

TEST(Thresholds, DeepLightIntruderSkipsTheHlBand) {
  // Fully immersed and as dense as water: its contacts carry no weight at all.
  const auto t = compute_thresholds(saturated_medium(), Shape::disc(0.01), 1000.0, 0.02);
  EXPECT_NEAR(t.gamma_gel_immersed, 0.0, 1e-15);
  EXPECT_EQ(classify(0.5 * t.gamma_hl, t), Regime::rigid);
  EXPECT_EQ(classify(1.5 * t.gamma_hl, t), Regime::gel);
  const auto m = regime_margin(1.5 * t.gamma_hl, t);
  EXPECT_EQ(m.nearest, "Gamma_HL");
}

TEST(Thresholds, MarginPointsToTheNearestBoundary) {
  const auto t = compute_thresholds(saturated_medium(), Shape::sphere(0.02), 1030.0, 0.0);
  auto m = regime_margin(t.gamma_hl + 0.001, t);
  EXPECT_EQ(m.nearest, "Gamma_HL");
  EXPECT_NEAR(m.margin, 0.001, 1e-15);
  m = regime_margin(t.gamma_gel_immersed - 0.002, t);
  EXPECT_EQ(m.nearest, "Gamma_GEL_im");
  EXPECT_NEAR(m.margin, -0.002, 1e-15);
  EXPECT_EQ(m.regime, Regime::hl);
}

TEST(Thresholds, ClassifyNeverReturnsARegimeForNan) {
  // NaN compares false with every boundary and used to fall through to G.E.L.
  const auto t = compute_thresholds(saturated_medium(), Shape::sphere(0.02), 1030.0, 0.0);
  EXPECT_THROW(classify(std::nan(""), t), liquefy::NumericalError);
  auto bad = t;
  bad.gamma_gel_immersed = std::nan("");
  EXPECT_THROW(classify(0.1, bad), liquefy::NumericalError);
  EXPECT_THROW(regime_margin(0.1, bad), liquefy::NumericalError);
  // What NaN sizes used to produce: a zero-volume sphere's immersed fraction is 0/0.
  const auto degenerate = compute_thresholds(saturated_medium(), Shape::sphere(1e-300), 1030.0, 0.0);
  EXPECT_THROW(classify(0.1, degenerate), liquefy::NumericalError);
}
