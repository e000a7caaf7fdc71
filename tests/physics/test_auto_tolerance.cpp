// --model auto against its promise (SinkOptions::tolerance): over a few hundred random valid
// scenes, every pick's curve lies within tolerance x D of the inertial model's, solved by
// CVODE at rtol 1e-11 (D = |h0 - h_eq|, or the intruder height without an equilibrium).
// SI units throughout (kg/m^3, m, s, Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "draw.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

// This file's scenes: the same every run.
struct Draw : liquefy::test::Draw {
  Draw() : liquefy::test::Draw(20240611) {}
};

// A random valid scene (inside every range the scene reader allows) and a tolerance.
struct Case {
  physics::Scene scene;
  double tolerance = 1e-2;
};

Case random_case(Draw& d) {
  Case c;
  auto& s = c.scene;
  // Light beads (the lab's 1050) as well as mineral grains: near h_eq only a light medium
  // has an H.L. band (Gamma_GEL_im < Gamma_HL once V_im(h0) > V rho_B / rho_s).
  s.medium.grain_density = d.chance(0.3) ? d.uniform(1020.0, 1100.0) : d.uniform(1100.0, 2800.0);
  s.medium.fluid_density = 1000.0;
  s.medium.porosity = d.uniform(0.3, 0.45);
  s.medium.friction = d.uniform(0.3, 0.8);
  s.medium.saturated = !d.chance(0.04);
  const int kind = static_cast<int>(d.uniform(0.0, 3.0));
  if (kind == 0)
    s.intruder.shape = physics::Shape::sphere(d.log_uniform(1e-3, 1.0));
  else if (kind == 1)
    s.intruder.shape = physics::Shape::disc(d.log_uniform(1e-3, 1.0));
  else
    s.intruder.shape =
        physics::Shape::box(d.log_uniform(1.0, 30.0), d.log_uniform(1.0, 30.0), d.log_uniform(0.5, 30.0));
  const auto& shape = s.intruder.shape;
  const double H = physics::shape_height(shape);
  const double rho_eff = physics::effective_density(s.medium);
  // Mostly floating (an equilibrium), some sinking through (rho_B > rho_eff).
  s.intruder.density = d.chance(0.1) ? rho_eff * d.uniform(1.01, 1.5) : rho_eff * d.uniform(0.2, 0.95);
  const auto h_eq = s.medium.saturated ? physics::isostatic_depth(shape, s.intruder.density, rho_eff) : std::nullopt;
  // h0 on the way down to h_eq (or anywhere on an intruder that sinks through), or close
  // to h_eq on either side (where the linear model is accurate), but not so close that
  // D = |h0 - h_eq| is below what double precision resolves against H at the tightest
  // tolerance (min_ode_rtol). (Deeper than h_eq an
  // intruder is buoyed up and Gamma_GEL_im < Gamma_HL: no H.L. band.)
  double h0 = d.uniform(0.0, 0.9) * (h_eq ? std::min(*h_eq, H) : H);
  if (h_eq && d.chance(0.35)) h0 = std::clamp(*h_eq + (d.chance(0.3) ? 1 : -1) * d.log_uniform(1e-5, 0.1) * H, 0.0, H);
  s.intruder.initial_depth = h0;
  if (!h_eq && s.medium.saturated && d.chance(0.5)) s.medium.layer_thickness = h0 + d.uniform(0.1, 2.0) * H;

  // Shaking in the rigid band, in H.L. (where the scene has one) or in G.E.L.
  const auto th = physics::compute_thresholds(s.medium, shape, s.intruder.density, h0);
  const double band = d.uniform(0.0, 1.0);
  const bool has_hl = th.gamma_gel_immersed > th.gamma_hl;
  const double gel_lo = std::max(th.gamma_gel_immersed, th.gamma_hl);
  const double gamma = band < 0.1             ? d.uniform(0.2, 0.95) * th.gamma_hl
                       : band < 0.8 && has_hl ? d.uniform(th.gamma_hl, th.gamma_gel_immersed)
                                              : d.uniform(1.0, 1.5) * gel_lo;
  const double f = d.log_uniform(0.5, 10.0);
  physics::Shaking sh;
  sh.frequency = f;
  sh.amplitude = gamma * standard_gravity / std::pow(2.0 * pi * f, 2);
  // The drag constant from the inertial ratio m/(alpha tau), drawn over 1e-7 .. 1 so that
  // every rung has scenes (m/(alpha tau) = rho_B V ln2^2 / (beta g rho_eff t_half^2)).
  s.shaking = sh;
  SinkingParameters p = make_parameters(s);
  const double q = d.log_uniform(1e-7, 1.0);
  const double t_half = std::sqrt(p.mass * ln2 * ln2 / (p.beta * p.g * p.rho_eff * q));
  s.drag.constant = t_half * sh.pgv();
  if (d.chance(0.3)) s.shaking->duration = d.log_uniform(0.05, 5.0) * t_half;
  c.tolerance = d.log_uniform(1e-4, 1e-2);
  return c;
}

// max_i |h_pick(t_i) - h_ref(t_i)| / D over the pick's output times that the reference also
// records (the reference runs on the same output grid to the pick's end).
double curve_error(const SinkReport& r, const SinkingParameters& p, double d) {
  const auto& pick = r.result;
  Schedule s;
  s.h0 = r.h0;
  s.t_end = pick.t.back();
  s.output_interval = pick.t.size() > 1 ? pick.t[1] - pick.t[0] : 1.0;
  if (!(s.t_end > 0.0)) return 0.0;
  IntegratorOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-11 * d;
  o.max_steps = 10000000;
  SundialsIntegrator cv(o);
  const auto ref = cv.integrate({Model::inertial, p}, s);
  EXPECT_TRUE(is_success(ref.status)) << ref.message;
  double e = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < pick.t.size(); ++i) {
    while (j < ref.t.size() && ref.t[j] < pick.t[i] - 1e-9 * s.output_interval) ++j;
    if (j < ref.t.size() && std::abs(ref.t[j] - pick.t[i]) <= 1e-9 * s.output_interval)
      e = std::max(e, std::abs(pick.h[i] - ref.h[j]));
  }
  return e / d;
}

}  // namespace

TEST(AutoTolerance, EveryPickMeetsItsToleranceAgainstTheInertialReference) {
  Draw d;
  std::map<Rung, int> picks;
  double worst = 0.0;                     // of measured error / tolerance
  std::map<Rung, double> worst_of_bound;  // measured error / the rung's bound
  constexpr int n_scenes = 300;
  for (int k = 0; k < n_scenes; ++k) {
    const Case c = random_case(d);
    SinkOptions o;
    o.tolerance = c.tolerance;
    // Dense enough that the curve's largest departure is sampled: the inertial lag peaks
    // over about tau, and the span is about 7 tau.
    o.output_points = 2001;
    const SinkReport r = run_sink(c.scene, o);
    ASSERT_TRUE(r.choice.rung) << k;
    ASSERT_TRUE(is_success(r.result.status)) << k << ": " << r.result.message;
    ++picks[*r.choice.rung];
    ASSERT_TRUE(r.choice.bound && *r.choice.bound <= c.tolerance) << k;
    const auto& h = r.result.h;
    if (*r.choice.rung == Rung::threshold_only) {
      // Rigid or dry: the threshold model's answer is exactly no motion.
      EXPECT_TRUE(!c.scene.medium.saturated || r.regime == physics::Regime::rigid) << k;
      for (double x : h) EXPECT_EQ(x, r.h0) << k;
      continue;
    }
    const SinkingParameters p = make_parameters(c.scene);
    const double D = motion_scale(p, r.h0);
    if (D == 0.0) continue;
    const double e = curve_error(r, p, D);
    worst = std::max(worst, e / c.tolerance);
    if (*r.choice.bound > 0.0)
      worst_of_bound[*r.choice.rung] = std::max(worst_of_bound[*r.choice.rung], e / *r.choice.bound);
    // The bound itself holds (so the tolerance does), up to rounding of the exact rungs'
    // closed forms (bound 0): 1e-16 H / D with D >= 1e-5 H is below 1e-9.
    EXPECT_LE(e, *r.choice.bound + 1e-9) << "scene " << k << ": " << rung_names.name(*r.choice.rung) << " "
                                         << physics::shape_names.name(c.scene.intruder.shape.kind) << ", bound "
                                         << *r.choice.bound << ", measured " << e << "\n"
                                         << r.explanation();
  }
  std::printf("[ auto     ] %d scenes, worst measured error = %.3g of the tolerance; picks:", n_scenes, worst);
  for (const auto& [rung, n] : picks) std::printf(" %s %d", std::string(rung_names.name(rung)).c_str(), n);
  std::printf("\n[ auto     ] worst measured error / bound:");
  for (const auto& [rung, x] : worst_of_bound) std::printf(" %s %.3g", std::string(rung_names.name(rung)).c_str(), x);
  std::printf("\n");
  // The test means something only if every rung was picked somewhere.
  for (Rung rung :
       {Rung::threshold_only, Rung::exact_overdamped, Rung::linear, Rung::overdamped_ode, Rung::inertial_ode})
    EXPECT_GT(picks[rung], 0) << rung_names.name(rung) << " never picked";
}
