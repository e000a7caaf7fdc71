// The paper's numbers (Clement et al., sections "Thresholds delimiting flow types",
// "Final intruder position", "Theoretical point of view"), reproduced from the formulas.
// Tolerances are the paper's own rounding: it quotes three significant figures.
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/sink.hpp"

using namespace liquefy;
using namespace liquefy::physics;

namespace {

Medium lab_medium(double phi) { return Medium{1050.0, 1000.0, phi, 0.48, true, {}}; }
Medium dem_medium() { return Medium{1050.0, 1000.0, 0.197, 0.6, true, {}}; }

}  // namespace

TEST(PaperNumbers, EffectiveDensityOfTheLabPackIs1032) {
  // phi = 0.345 .. 0.365 -> rho_eff = 1032.75 .. 1031.75: the paper's 1032.2 +- 0.4 is the
  // centre 1032.25 and the half-range 0.5, rounded.
  const double hi = effective_density(lab_medium(0.345));
  const double lo = effective_density(lab_medium(0.365));
  EXPECT_NEAR(0.5 * (hi + lo), 1032.2, 0.05 + 1e-9);
  EXPECT_NEAR(0.5 * (hi - lo), 0.4, 0.1 + 1e-9);
  for (double phi = 0.345; phi <= 0.365; phi += 0.005)
    EXPECT_NEAR(effective_density(lab_medium(phi)), 1032.2, 0.55);
}

TEST(PaperNumbers, RigidToHlThresholdOfLabAndSimulation) {
  const auto lab = compute_thresholds(lab_medium(0.355), Shape::sphere(0.02), 1030.0, 0.0);
  const auto dem = compute_thresholds(dem_medium(), Shape::disc(0.012), 1000.0, 0.0);
  EXPECT_NEAR(lab.gamma_hl, 0.0229, 0.00005);
  EXPECT_NEAR(dem.gamma_hl, 0.0286, 0.00005);
}

TEST(PaperNumbers, GelThresholdOfTheHalfImmersedSimulationDiscIsPointThree) {
  const Shape disc = Shape::disc(0.012);
  const double h0 = depth_for_immersed_volume(disc, 0.5 * volume(disc));
  EXPECT_NEAR(h0, 0.012, 1e-15);  // half its volume at half its height
  const auto t = compute_thresholds(dem_medium(), disc, 1000.0, h0);
  EXPECT_NEAR(t.gamma_gel_immersed, 0.3, 1e-12);
}

TEST(PaperNumbers, GelThresholdOfTheLabSphereTwelvePercentImmersed) {
  const Shape sphere = Shape::sphere(0.02);
  const double h0 = depth_for_immersed_volume(sphere, 0.12 * volume(sphere));
  const auto t = compute_thresholds(lab_medium(0.355), sphere, 1030.0, h0);
  EXPECT_NEAR(t.gamma_gel_immersed, 0.424, 0.0005);
}

TEST(PaperNumbers, LinearizedHalfLifeIsCOverPgv) {
  // eq. tdemi2: t_half = C / PGV. Measure the half-life of the linearized trajectory itself.
  for (double f : {7.0, 12.0, 24.0}) {
    auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", {"shaking.frequency=" + std::to_string(f)});
    auto p = sinking::make_parameters(loaded.scene);
    sinking::ClosedFormIntegrator cf({});
    sinking::Schedule s;
    s.h0 = loaded.scene.intruder.initial_depth;
    s.t_end = 5.0;
    s.output_interval = 0.01;
    const auto r = cf.integrate({sinking::Model::linear, p}, s);
    // H(t) = (h_eq - h) / (h_eq - h0) crosses 1/2 at t_half: find it between samples.
    const double C = loaded.scene.drag.constant, pgv = loaded.scene.shaking->pgv();
    const double heq = *p.h_eq;
    double t_half = -1.0;
    for (std::size_t i = 1; i < r.t.size(); ++i) {
      const double H0 = (heq - r.h[i - 1]) / (heq - s.h0), H1 = (heq - r.h[i]) / (heq - s.h0);
      if (H0 >= 0.5 && H1 < 0.5) {
        // ln H is linear in t for the exponential: interpolate there, exactly.
        t_half = r.t[i - 1] + (std::log(0.5) - std::log(H0)) / (std::log(H1) - std::log(H0)) * (r.t[i] - r.t[i - 1]);
        break;
      }
    }
    EXPECT_NEAR(t_half, C / pgv, 1e-9 * C / pgv) << "f = " << f;
  }
}

TEST(PaperNumbers, DragCoefficientReproducesThePaperFormula) {
  // alpha = beta g rho_eff T0 V0 / (ln 2 PGV) with T0 V0 = 1.7 s x 0.012 m/s = 0.0204 m.
  auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", {"drag.constant=0.0204"});
  const auto p = sinking::make_parameters(loaded.scene);
  const double expected = p.beta * 9.81 * p.rho_eff * 1.7 * 0.012 / (std::log(2.0) * loaded.scene.shaking->pgv());
  EXPECT_NEAR(p.alpha, expected, 1e-12 * expected);
}
