// One model choice for `sink` and `sink --batch`: over random scenes (sphere, disc and box
// footing; rigid, H.L. and G.E.L.; floating or sinking through; with and without a duration and
// a layer bottom; tolerances from 1e-5 to 0.3), the batch's estimate takes the decision that
// run_sink takes under --model auto: threshold-only where it needs no integration, the closed
// form (same model, status, end and depth) where run_sink runs it, the overdamped travel time
// where run_sink integrates a round intruder's overdamped model, and needs_integration
// everywhere else. Also the decision's own invariants. SI units (kg/m^3, m, s, Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "draw.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/estimate.hpp"
#include "liquefy/sinking/model_choice.hpp"
#include "liquefy/sinking/sink.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

// This file's scenes: the same every run.
struct Draw : liquefy::test::Draw {
  Draw() : liquefy::test::Draw(20261218) {}
};

enum class Band { rigid, hl, gel };

// A random scene of `kind` in `band`, with drag over a range that puts it on every rung.
physics::Scene random_scene(Draw& d, physics::ShapeKind kind, Band band) {
  physics::Scene s;
  s.medium.grain_density = d.uniform(1500.0, 2700.0);
  s.medium.fluid_density = 1000.0;
  s.medium.porosity = d.uniform(0.3, 0.45);
  s.medium.friction = d.uniform(0.3, 0.8);
  s.medium.saturated = !d.chance(0.05);
  const double r = d.log_uniform(1e-3, 1.0);
  s.intruder.shape = kind == physics::ShapeKind::sphere ? physics::Shape::sphere(r)
                     : kind == physics::ShapeKind::disc
                         ? physics::Shape::disc(r)
                         : physics::Shape::box(r, r * d.uniform(1.0, 4.0), r * d.uniform(0.2, 2.0));
  const double rho_eff = physics::effective_density(s.medium);
  // Mostly floating (rho_B < rho_eff), sometimes sinking through.
  s.intruder.density = rho_eff * (d.chance(0.1) ? d.uniform(1.02, 1.5) : d.uniform(0.1, 0.95));
  const double H = physics::shape_height(s.intruder.shape);
  const auto h_eq = physics::isostatic_depth(s.intruder.shape, s.intruder.density, rho_eff);
  const double h_ref = h_eq ? *h_eq : H;
  s.intruder.initial_depth = d.chance(0.8) ? d.uniform(0.0, 0.95) * h_ref : std::min(H, h_ref * d.uniform(1.01, 1.3));
  // A layer bottom sometimes, on the way or beyond it.
  if (d.chance(0.2))
    s.medium.layer_thickness = std::max(1.01 * s.intruder.initial_depth + 1e-3 * H, h_ref * d.uniform(0.7, 1.5));
  physics::Shaking sh;
  sh.frequency = d.log_uniform(0.5, 10.0);
  const auto th = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const double gamma = band == Band::rigid ? th.gamma_hl * d.uniform(0.1, 0.95)
                       : band == Band::gel ? th.gamma_gel_immersed * d.uniform(1.05, 2.0)
                                           : d.uniform(th.gamma_hl, std::max(th.gamma_hl, th.gamma_gel_immersed));
  sh.amplitude = gamma * standard_gravity / std::pow(2.0 * pi * sh.frequency, 2);
  s.shaking = sh;
  // m/(alpha tau) over 1e-6 .. 1: from strongly overdamped to oscillating.
  const SinkingParameters p = make_parameters(s);
  const double q = d.log_uniform(1e-6, 1.0);
  const double t_half = std::sqrt(p.mass * ln2 * ln2 / (p.beta * p.g * p.rho_eff * q));
  s.drag.constant = std::clamp(t_half * s.shaking->pgv(), 1e-9, 1e6);
  if (d.chance(0.6)) s.shaking->duration = d.log_uniform(0.05, 8.0) * t_half;
  return s;
}

}  // namespace

TEST(ModelChoice, BatchEstimateTakesSinksDecisionOnRandomScenes) {
  Draw d;
  std::map<EstimatePath, int> paths;
  std::map<Rung, int> rungs;
  const physics::ShapeKind kinds[] = {physics::ShapeKind::sphere, physics::ShapeKind::disc, physics::ShapeKind::box};
  const double tolerances[] = {1e-5, 1e-3, 2e-2, 0.3};
  for (int k = 0; k < 540; ++k) {
    const physics::ShapeKind kind = kinds[k % 3];
    const Band band = static_cast<Band>((k / 3) % 3);
    const physics::Scene sc = random_scene(d, kind, band);
    SinkOptions o;
    o.tolerance = tolerances[(k / 9) % 4];
    const SinkReport r = run_sink(sc, o);
    const SinkEstimate e = estimate_sink(sc, o);
    ++paths[e.path];
    ASSERT_TRUE(r.choice.rung) << k;
    ++rungs[*r.choice.rung];
    const std::string at = "scene " + std::to_string(k) + " " + std::string(physics::shape_names.name(kind)) +
                           " rung " + std::string(rung_names.name(*r.choice.rung)) + " " + r.choice.integrator;
    EXPECT_EQ(e.regime, r.regime) << at;
    if (!r.choice.model) {
      EXPECT_EQ(e.path, sc.medium.saturated ? EstimatePath::rigid : EstimatePath::dry) << at;
      continue;
    }
    if (r.choice.method == Method::closed_form) {
      ASSERT_EQ(e.path, EstimatePath::closed_form) << at;
      EXPECT_EQ(e.model, r.choice.model) << at;
      EXPECT_EQ(e.integrator, r.choice.integrator) << at;
      EXPECT_EQ(e.status, r.result.status) << at;
      // The same curve at the same end: to rounding of D.
      const SinkingParameters p = make_parameters(sc);
      EXPECT_EQ(e.t_end, r.t_end) << at;
      EXPECT_NEAR(e.h_final, r.h_final, 1e-13 * depth_scale(p, sc.intruder.initial_depth)) << at;
    } else if (r.choice.model == Model::overdamped && kind != physics::ShapeKind::box && r.h_eq) {
      // The travel time falls back to needs_integration only for a disc within about 1 % of
      // neutral or zero density, which these draws (10 % .. 95 % of rho_eff) avoid.
      ASSERT_EQ(e.path, EstimatePath::overdamped_travel) << at;
      EXPECT_EQ(e.model, Model::overdamped) << at;
    } else {
      EXPECT_EQ(e.path, EstimatePath::needs_integration) << at;
    }
  }
  // Every path and every rung drawn, often enough to mean something.
  for (EstimatePath path : {EstimatePath::rigid, EstimatePath::dry, EstimatePath::closed_form,
                            EstimatePath::overdamped_travel, EstimatePath::needs_integration})
    EXPECT_GE(paths[path], 10) << static_cast<int>(path);
  for (Rung rung :
       {Rung::threshold_only, Rung::exact_overdamped, Rung::linear, Rung::overdamped_ode, Rung::inertial_ode})
    EXPECT_GE(rungs[rung], 10) << rung_names.name(rung);
}

// The decision's shape: the rungs in the ladder's order up to the first accepted one, which is
// the pick; nothing accepted above the tolerance but the inertial ODE (the reference model,
// nothing finer exists); the pick's integrator is --integrator auto's for the pick's model.
TEST(ModelChoice, DecisionStopsAtTheFirstRungWithinTheTolerance) {
  Draw d;
  const physics::ShapeKind kinds[] = {physics::ShapeKind::sphere, physics::ShapeKind::disc, physics::ShapeKind::box};
  for (int k = 0; k < 600; ++k) {
    const physics::Scene sc = random_scene(d, kinds[k % 3], Band::hl);
    const SinkingParameters p = make_parameters(sc);
    SinkOptions o;
    const Schedule s = make_schedule(sc, p, o);
    const double tol = d.log_uniform(1e-6, 0.5);
    const auto regime = physics::classify(
        sc.shaking->gamma(),
        physics::compute_thresholds(sc.medium, sc.intruder.shape, sc.intruder.density, sc.intruder.initial_depth));
    const LadderDecision dec = decide_ladder(sc.medium.saturated, regime, p, s, tol, o.integrator_options.rtol);
    const auto rs = dec.rungs();
    ASSERT_FALSE(rs.empty()) << k;
    for (std::size_t i = 0; i < rs.size(); ++i) {
      EXPECT_EQ(static_cast<std::size_t>(rs[i].rung), i) << k;
      EXPECT_EQ(rs[i].accepted, i + 1 == rs.size()) << k;
      if (!rs[i].applies()) {
        EXPECT_FALSE(std::isfinite(rs[i].bound)) << k;
      }
      if (rs[i].accepted && rs[i].rung != Rung::inertial_ode) {
        EXPECT_LE(rs[i].bound, tol) << k;
      }
      if (!rs[i].accepted && std::isfinite(rs[i].bound)) {
        EXPECT_GT(rs[i].bound, tol) << k;
      }
    }
    if (!dec.model) {
      EXPECT_EQ(dec.pick().rung, Rung::threshold_only) << k;
      continue;
    }
    const IntegratorPick pick = pick_integrator({*dec.model, p}, s);
    EXPECT_EQ(dec.integrator.integrator, pick.integrator) << k;
    EXPECT_EQ(dec.integrator.closed_form_refused, pick.closed_form_refused) << k;
    EXPECT_NE(find_integrator(auto_integrator_names.name(dec.integrator.integrator)), nullptr) << k;
  }
}
