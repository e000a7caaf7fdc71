// The paper's numbers (Clement et al., sections "Thresholds delimiting flow types",
// "Final intruder position", "Theoretical point of view"), reproduced from the formulas.
// Tolerances are the paper's own rounding: it quotes three significant figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

using namespace liquefy;
using namespace liquefy::physics;

namespace {

Medium lab_medium(double phi) { return Medium{1050.0, 1000.0, phi, 0.48, true, {}}; }
Medium dem_medium() { return Medium{1050.0, 1000.0, 0.197, 0.6, true, {}}; }

}  // namespace

TEST(PaperNumbers, EffectiveDensityOfTheLabPackIs1032) {
  // rho_eff = phi rho_w + (1 - phi) rho_s is linear in phi: at the ends of the measured
  // porosities 0.345 .. 0.365 it is exactly 1032.75 and 1031.75 (rho_s - rho_w = 50 kg/m^3
  // times 0.02 of porosity spans 1 kg/m^3). The paper's "1032.2 +- 0.4" is that span rounded
  // to its three quoted figures: centre 1032.25 -> 1032.2 and half-width 0.5 -> 0.4, so its
  // interval [1031.8, 1032.6] lies inside ours rather than equal to it. What must hold is that
  // the two describe the same packing: the intervals overlap (they do, by 0.8 kg/m^3).
  EXPECT_NEAR(effective_density(lab_medium(0.345)), 1032.75, 1e-9);
  EXPECT_NEAR(effective_density(lab_medium(0.365)), 1031.75, 1e-9);
  const double ours_lo = effective_density(lab_medium(0.365)), ours_hi = effective_density(lab_medium(0.345));
  const double paper_lo = 1032.2 - 0.4, paper_hi = 1032.2 + 0.4;
  EXPECT_LE(std::max(ours_lo, paper_lo), std::min(ours_hi, paper_hi)) << "the intervals do not overlap";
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

namespace {

// The time at which (h_eq - h) / (h_eq - h0) falls through 1/2 on a trajectory, interpolated
// in ln H, which is straight for an exponential (and nearly so near equilibrium).
double half_life_of(const sinking::IntegrationResult& r, double h_eq, double h0) {
  for (std::size_t i = 1; i < r.t.size(); ++i) {
    const double H0 = (h_eq - r.h[i - 1]) / (h_eq - h0), H1 = (h_eq - r.h[i]) / (h_eq - h0);
    if (H0 >= 0.5 && H1 < 0.5)
      return r.t[i - 1] + (std::log(0.5) - std::log(H0)) / (std::log(H1) - std::log(H0)) * (r.t[i] - r.t[i - 1]);
  }
  return -1.0;
}

// The half-life of the overdamped ODE alpha h' = g (rho_B V - rho_eff V_im(h)) started a
// distance x0 = -eps H above h_eq, by CVODE at a tolerance far below the effect measured.
double ode_half_life(const sinking::SinkingParameters& p, double eps) {
  const double H = shape_height(p.shape);
  sinking::SundialsIntegrator cv({1e-12, 1e-22, 1000000});
  sinking::Schedule s;
  s.h0 = *p.h_eq - eps * H;
  s.t_end = 3.0 * p.tau;
  s.output_interval = 1e-3 * p.tau;
  const auto r = cv.integrate({sinking::Model::overdamped, p}, s);
  EXPECT_TRUE(sinking::is_success(r.status));
  return half_life_of(r, *p.h_eq, s.h0);
}

// First-order relative departure of that half-life from the linearized one. With
// x = h - h_eq, V_im(h) - V_im(h_eq) = beta x + S' x^2 / 2 + O(x^3), so
// x' = -(x + c x^2) / tau, c = S'(h_eq) / (2 beta), solved exactly by
// ln(x / (1 + c x)) = ln(x0 / (1 + c x0)) - t / tau: the half-life is
// tau (ln 2 - c x0 / 2 + O(x0^2)), a relative departure c |x0| / (2 ln 2) = O(eps).
double first_order_departure(const sinking::SinkingParameters& p, double eps) {
  const double H = shape_height(p.shape), d = 1e-6 * H;
  const double s_prime = (waterline_area(p.shape, *p.h_eq + d) - waterline_area(p.shape, *p.h_eq - d)) / (2 * d);
  return std::abs(s_prime / (2.0 * p.beta) * eps * H) / (2.0 * ln2);
}

}  // namespace

TEST(PaperNumbers, LinearizedHalfLifeIsCOverPgv) {
  // eq. tdemi2: t_half = C / PGV is the half-life of the sinking linearized about h_eq. It is
  // measured here on the overdamped ODE itself, started close to h_eq: it tests the drag
  // coefficient alpha = beta g rho_eff C / (ln 2 PGV) through the dynamics, not tau.
  for (double f : {7.0, 12.0, 24.0}) {
    auto loaded =
        io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", {"shaking.frequency=" + std::to_string(f)});
    const auto p = sinking::make_parameters(loaded.scene);
    const double expected = loaded.scene.drag.constant / loaded.scene.shaking->pgv();
    for (double eps : {1e-3, 1e-4}) {
      // The nonlinearity of V_im shifts the half-life by O(eps) (first_order_departure);
      // 1.5 times that first-order term bounds it with the O(eps^2) rest, plus 1e-7 for
      // the integration and the interpolation.
      const double tol = 1.5 * first_order_departure(p, eps) + 1e-7;
      EXPECT_NEAR(ode_half_life(p, eps) / expected, 1.0, tol) << "f = " << f << " eps = " << eps;
    }
    // The linear model's tau, derived from alpha, gives the same half-life.
    EXPECT_NEAR(p.tau * ln2, expected, 1e-12 * expected) << "f = " << f;
  }
}

TEST(PaperNumbers, HalfLifeDepartsFromCOverPgvAtFirstOrderInThePerturbation) {
  // The tolerance above rests on the departure being O(eps): check its first-order term.
  auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml");
  const auto p = sinking::make_parameters(loaded.scene);
  const double expected = loaded.scene.drag.constant / loaded.scene.shaking->pgv();
  const double big = std::abs(ode_half_life(p, 1e-2) / expected - 1.0);
  const double small = std::abs(ode_half_life(p, 1e-3) / expected - 1.0);
  EXPECT_NEAR(small, first_order_departure(p, 1e-3), 0.05 * first_order_departure(p, 1e-3));
  EXPECT_GT(big / small, 7.0);
  EXPECT_LT(big / small, 13.0);
}

TEST(PaperNumbers, PgvExponentScalesTheHalfLife) {
  // With n != 1: t_half = (C / PGV) (PGV / pgv_reference)^(1 - n), equal to C / PGV at the
  // reference PGV whatever n.
  for (double n : {0.5, 1.5, 2.0}) {
    for (double f : {7.0, 12.0, 24.0}) {
      auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml",
                                   {"shaking.frequency=" + std::to_string(f), "drag.pgv_exponent=" + std::to_string(n),
                                    "drag.pgv_reference=0.02"});
      const double C = loaded.scene.drag.constant, pgv = loaded.scene.shaking->pgv();
      const double expected = C / pgv * std::pow(pgv / 0.02, 1.0 - n);
      const auto p = sinking::make_parameters(loaded.scene);
      EXPECT_NEAR(p.tau * ln2, expected, 1e-12 * expected) << "n = " << n << " f = " << f;
      EXPECT_NEAR(ode_half_life(p, 1e-4) / expected, 1.0, 1.5 * first_order_departure(p, 1e-4) + 1e-7)
          << "n = " << n << " f = " << f;
      const auto r = sinking::run_sink(loaded.scene, loaded.solver);
      EXPECT_NEAR(r.drag_t_half, expected, 1e-12 * expected);
    }
    DragLaw law;
    law.pgv_exponent = n;
    law.pgv_reference = 0.02;
    EXPECT_NEAR(half_life(law, 0.02), law.constant / 0.02, 1e-15) << "n = " << n;
  }
}

TEST(PaperNumbers, DragCoefficientReproducesThePaperFormula) {
  // alpha = beta g rho_eff T0 V0 / (ln 2 PGV) with T0 V0 = 1.7 s x 0.012 m/s = 0.0204 m.
  auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", {"drag.constant=0.0204"});
  const auto p = sinking::make_parameters(loaded.scene);
  const double expected = p.beta * 9.81 * p.rho_eff * 1.7 * 0.012 / (std::log(2.0) * loaded.scene.shaking->pgv());
  EXPECT_NEAR(p.alpha, expected, 1e-12 * expected);
}
