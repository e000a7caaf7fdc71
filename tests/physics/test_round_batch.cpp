// Spheres and discs without an ODE per row: over random H.L. scenes, (1) the exact-overdamped
// integrator (now the closed-form travel time, or the disc's fitted series) against CVODE on
// the same overdamped model at rtol 1e-11, point by point; (2) sink --batch's estimate against
// run_sink under --model auto: the same model wherever the ladder takes a first-order one, the
// same depth to the ODE share of the ladder's bound where run_sink integrates it, to rounding
// where both use the linear closed form, and needs_integration where the ladder goes inertial.
// SI units throughout (kg/m^3, m, s, Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "draw.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/estimate.hpp"
#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/overdamped_travel.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

// This file's scenes: the same every run.
struct Draw : liquefy::test::Draw {
  Draw() : liquefy::test::Draw(20261217) {}
};

// A random saturated H.L. scene with a sphere or a disc floating (rho_B < rho_eff), drag over
// a range that puts it on every rung of the ladder, with or without a duration.
physics::Scene random_round_scene(Draw& d, bool sphere) {
  physics::Scene s;
  s.medium.grain_density = d.uniform(1020.0, 2700.0);
  s.medium.fluid_density = 1000.0;
  s.medium.porosity = d.uniform(0.3, 0.45);
  s.medium.friction = d.uniform(0.3, 0.8);
  const double r = d.log_uniform(1e-3, 1.0);
  s.intruder.shape = sphere ? physics::Shape::sphere(r) : physics::Shape::disc(r);
  const double rho_eff = physics::effective_density(s.medium);
  // Densities from 5 % to 98 % of the medium's: near both double roots of the sphere's cubic.
  s.intruder.density = rho_eff * (d.chance(0.15) ? (d.chance(0.5) ? d.uniform(0.05, 0.1) : d.uniform(0.95, 0.98))
                                                 : d.uniform(0.1, 0.95));
  const double H = physics::shape_height(s.intruder.shape);
  const double h_eq = *physics::isostatic_depth(s.intruder.shape, s.intruder.density, rho_eff);
  // On the way down (mostly), or a little deeper than h_eq (rising back).
  s.intruder.initial_depth = d.chance(0.8) ? d.uniform(0.0, 0.95) * h_eq : std::min(H, h_eq * d.uniform(1.01, 1.3));
  physics::Shaking sh;
  sh.frequency = d.log_uniform(0.5, 10.0);
  s.shaking = sh;
  for (int tries = 0; tries < 50; ++tries) {
    const auto th =
        physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
    if (th.gamma_gel_immersed > th.gamma_hl) {
      const double gamma = d.uniform(th.gamma_hl, th.gamma_gel_immersed);
      s.shaking->amplitude = gamma * standard_gravity / std::pow(2.0 * pi * sh.frequency, 2);
      break;
    }
    s.intruder.initial_depth *= 0.5;  // an intruder deep in a heavy medium has no H.L. band
  }
  const SinkingParameters p = make_parameters(s);
  // m/(alpha tau) over 1e-6 .. 1e-1: from strongly overdamped to overshooting.
  const double q = d.log_uniform(1e-6, 1e-1);
  const double t_half = std::sqrt(p.mass * ln2 * ln2 / (p.beta * p.g * p.rho_eff * q));
  s.drag.constant = t_half * s.shaking->pgv();
  if (d.chance(0.6)) s.shaking->duration = d.log_uniform(0.05, 8.0) * t_half;
  return s;
}

IntegrationResult cvode_reference(const SinkingProblem& pr, const Schedule& s, double d) {
  IntegratorOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-11 * d;
  o.max_steps = 10000000;
  return SundialsIntegrator(o).integrate(pr, s);
}

}  // namespace

TEST(RoundBatch, ExactOverdampedMatchesCvodeOnRandomSpheresAndDiscs) {
  // CVODE at rtol 1e-11 is good to ode_error_per_rtol rtol h_scale = 1e-9 h_scale (the
  // ladder's own count, measured in test_auto_tolerance); the closed form to rounding, the
  // disc's series to 1e-12 of the distance to h_eq. So max |h_exact - h_cvode| <= 1e-9 h_scale
  // with nothing to spare on the reference's side: the bar is 2e-9 h_scale.
  Draw d;
  int closed = 0;
  for (int k = 0; k < 240; ++k) {
    const bool sphere = k % 2 == 0;
    const physics::Scene sc = random_round_scene(d, sphere);
    const SinkingParameters p = make_parameters(sc);
    const double h0 = sc.intruder.initial_depth, D = motion_scale(p, h0);
    if (D < 1e-6 * physics::shape_height(p.shape)) continue;
    SinkOptions o;
    Schedule s = make_schedule(sc, p, o);
    const SinkingProblem pr{Model::overdamped, p};
    ASSERT_TRUE(ExactOverdampedIntegrator({}).supports(pr, s, nullptr)) << k;
    closed += OverdampedTravel::make(p, h0).ok();
    const auto exact = ExactOverdampedIntegrator({}).integrate(pr, s);
    ASSERT_TRUE(is_success(exact.status)) << k << ": " << exact.message;
    const auto ref = cvode_reference(pr, s, D);
    ASSERT_TRUE(is_success(ref.status)) << k << ": " << ref.message;
    ASSERT_EQ(exact.status, ref.status) << k;
    ASSERT_EQ(exact.t.size(), ref.t.size()) << k;
    double e = 0.0;
    for (std::size_t i = 0; i < exact.h.size(); ++i) e = std::max(e, std::abs(exact.h[i] - ref.h[i]));
    EXPECT_LE(e, 2e-9 * depth_scale(p, h0))
        << k << (sphere ? " sphere" : " disc") << " rho_B/rho_eff " << sc.intruder.density / p.rho_eff;
    if (exact.t_settled) {
      EXPECT_NEAR(*exact.t_settled, *ref.t_settled, 1e-6 * p.tau) << k;
    }
  }
  // The fast path answers (almost) every one of these: only a disc within about 1 % of
  // neutral or zero density falls back to quadrature.
  EXPECT_GE(closed, 220);
}

TEST(RoundBatch, EstimateTakesTheLaddersModelAndItsDepth) {
  // run_sink integrates the overdamped model by CVODE at the ladder's rtol, counted as
  // ode_error_bound(rtol) D = 100 rtol h_scale: the estimate (the exact curve) must lie
  // within that of run_sink's h_final (plus the settling band's own rounding, 1e-12 D).
  Draw d;
  std::map<EstimatePath, int> paths;
  for (int k = 0; k < 240; ++k) {
    const bool sphere = k % 2 == 1;
    const physics::Scene sc = random_round_scene(d, sphere);
    SinkOptions o;
    o.tolerance = d.log_uniform(1e-4, 5e-2);
    const SinkReport r = run_sink(sc, o);
    ASSERT_TRUE(is_success(r.result.status)) << k << ": " << r.result.message;
    const SinkEstimate e = estimate_sink(sc, o);
    ++paths[e.path];
    const SinkingParameters p = make_parameters(sc);
    const double h0 = sc.intruder.initial_depth, D = motion_scale(p, h0);
    ASSERT_TRUE(r.choice.model) << k;
    switch (*r.choice.model) {
      case Model::inertial: EXPECT_EQ(e.path, EstimatePath::needs_integration) << k; break;
      case Model::linear:
        ASSERT_EQ(e.path, EstimatePath::closed_form) << k;
        EXPECT_EQ(*e.model, Model::linear) << k;
        EXPECT_NEAR(e.h_final, r.h_final, 1e-12 * depth_scale(p, h0)) << k;
        break;
      case Model::overdamped: {
        ASSERT_EQ(e.path, EstimatePath::overdamped_travel)
            << k << " (a disc near neutral may fall back; none drawn here)";
        EXPECT_EQ(e.integrator, "exact-overdamped");
        const double bound = ode_error_bound(p, h0, r.choice.integrator_options.rtol) * D;
        EXPECT_NEAR(e.h_final, r.h_final, bound + 1e-12 * D) << k << " rtol " << r.choice.integrator_options.rtol;
        EXPECT_EQ(e.status, r.result.status) << k;
        break;
      }
    }
    if (e.path == EstimatePath::overdamped_travel) {
      EXPECT_NEAR(e.settlement, r.settlement, std::abs(e.h_final - r.h_final) + 1e-15) << k;
      // The end: the duration, or the settling time, which CVODE's event locates to its depth
      // error over the speed there.
      const double speed = std::abs(net_force(p, e.h_final)) / p.alpha;
      const double bound = ode_error_bound(p, h0, r.choice.integrator_options.rtol) * D + 1e-12 * D;
      EXPECT_NEAR(e.t_end, r.t_end, e.status == IntegrationStatus::settled ? 2.0 * bound / speed : 1e-12 * r.t_end)
          << k;
    }
  }
  // Each branch drawn often enough to mean something.
  EXPECT_GE(paths[EstimatePath::overdamped_travel], 40);
  EXPECT_GE(paths[EstimatePath::needs_integration], 20);
  EXPECT_GE(paths[EstimatePath::closed_form], 3);
}
