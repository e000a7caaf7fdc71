// Every registered integrator against a tight CVODE BDF reference on the lab scene: the
// trajectory to its tolerance, the events at the reference's times, the orders of the
// fixed-step methods, failures reported as statuses (Euler past its stability limit, a step
// budget), the exact overdamped solution, and the implicit methods on the stiffest drag.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <tuple>

#include "fixtures.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/step_integrator.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

using liquefy::test::scene;
using liquefy::test::span;

// Max |h - h_ref| over the shared output points, over |h_eq - h0| (the size of the motion).
double relative_error(const IntegrationResult& r, const IntegrationResult& ref, double scale) {
  double e = 0.0;
  const std::size_t n = std::min(r.h.size(), ref.h.size());
  for (std::size_t i = 0; i < n; ++i) e = std::max(e, std::abs(r.h[i] - ref.h[i]));
  return r.h.size() == ref.h.size() ? e / scale : INFINITY;
}

IntegrationResult reference(const SinkingProblem& pr, const Schedule& s) {
  return SundialsIntegrator({1e-12, 0.0, 10000000}).integrate(pr, s);
}

// The lab sphere, from rest at h0 over 10 t_half, a point every t_half / 10.
struct Lab {
  io::LoadedScene loaded = scene("lab_experiment.toml");
  SinkingParameters p = make_parameters(loaded.scene);
  double h0 = loaded.scene.intruder.initial_depth;
  double t_half = p.tau * ln2;
  Schedule s = span(h0, 10.0 * t_half, 0.1 * t_half);
  double scale = std::abs(*p.h_eq - h0);
};

// Options under which each method is asked for a relative accuracy of about 1e-8 of the
// motion: rtol for the adaptive ones, a step for the fixed-step ones.
IntegratorOptions accurate(std::string_view name) {
  IntegratorOptions o{1e-8, 0.0, 10000000};
  if (name == "euler") o.fixed_step = 1e-5;
  if (name == "rk4") o.fixed_step = 1e-3;
  return o;
}

// The first model of the lab scene an integrator supports: the inertial ODE, else the
// overdamped one (exact-overdamped), else the linear one (closed-form).
Model first_supported(const Integrator& integ, const SinkingParameters& p, const Schedule& s) {
  for (Model m : {Model::inertial, Model::overdamped, Model::linear})
    if (integ.supports({m, p}, s, nullptr)) return m;
  ADD_FAILURE() << integ.name() << " supports no model of the lab scene";
  return Model::linear;
}

// Tolerance on the error relative to the motion, under accurate(). Adaptive methods: their
// global error is the local tolerance rtol times a growth factor of the problem (measured
// 0.05 to 75 here: msbdf is the largest), so 100 rtol. Euler's error is C dt with C about
// 3 /s here (2.8e-5 at dt = 1e-5 s): 1e-4 leaves 3.5x. RK4's is C dt^4, 7e-10 at 1e-3 s:
// 1e-8. The exact solutions are exact to quadrature and rounding: 1e-9.
double tolerance(std::string_view name) {
  if (name == "euler") return 1e-4;
  if (name == "rk4") return 1e-8;
  if (name == "exact-overdamped" || name == "closed-form") return 1e-9;
  return 100 * 1e-8;
}

}  // namespace

TEST(Integrators, EveryRegisteredIntegratorSolvesTheLabSceneToItsTolerance) {
  Lab lab;
  std::set<std::string> tested;
  for (const auto& e : integrator_registry()) {
    auto integ = e.make(accurate(e.name));
    const Model m = first_supported(*integ, lab.p, lab.s);
    const SinkingProblem pr{m, lab.p};
    const auto r = integ->integrate(pr, lab.s);
    ASSERT_EQ(r.status, IntegrationStatus::reached_end) << e.name << ": " << r.message;
    const double err = relative_error(r, reference(pr, lab.s), lab.scale);
    EXPECT_LT(err, tolerance(e.name)) << e.name << " on the " << model_names.name(m) << " model";
    EXPECT_GT(r.stats.rhs_evals + (e.name == "closed-form" ? 1 : 0), 0) << e.name;
    tested.insert(std::string(e.name));
  }
  EXPECT_EQ(tested.size(), integrator_registry().size());
}

TEST(Integrators, ExactOverdampedAgreesWithTightCvodeForSphereDiscAndBox) {
  // cvode-bdf at rtol 1e-12 is itself good to about 1e-10 of the motion (100 rtol, see
  // tolerance()); the quadrature to 1e-13: 1e-9 checks both with a margin of ten.
  for (const char* name : {"lab_experiment.toml", "paper_dem.toml", "footing_on_sand.toml"}) {
    const auto sc = scene(name);
    const auto p = make_parameters(sc.scene);
    const double h0 = sc.scene.intruder.initial_depth;
    const SinkingProblem pr{Model::overdamped, p};
    auto s = span(h0, 10.0 * p.tau, 0.1 * p.tau);
    const auto exact = ExactOverdampedIntegrator({}).integrate(pr, s);
    ASSERT_EQ(exact.status, IntegrationStatus::reached_end) << name << ": " << exact.message;
    EXPECT_LT(relative_error(exact, reference(pr, s), std::abs(*p.h_eq - h0)), 1e-9) << name;
    // The settling time too: the depth band's crossing, tau ln(1000) for the linear box.
    s.settle_tolerance = 1e-3;
    s.t_end = 100.0 * p.tau;
    const auto es = ExactOverdampedIntegrator({}).integrate(pr, s);
    const auto rs = reference(pr, s);
    ASSERT_TRUE(es.t_settled && rs.t_settled) << name;
    EXPECT_NEAR(*es.t_settled, *rs.t_settled, 1e-7 * p.tau) << name;
  }
}

TEST(Integrators, EulerIsFirstAndRk4FourthOrder) {
  // Halving the step divides the error by 2^order once the step is in the asymptotic range
  // and the error far above rounding: steps from t_half / 40 down (errors 1e-3 .. 1e-12 of the
  // motion). The observed order drifts from the nominal by O(dt) terms: +-0.15 for Euler and
  // +-0.3 for RK4 (whose error constant changes faster with the step) bound that drift.
  Lab lab;
  const SinkingProblem pr{Model::inertial, lab.p};
  const auto ref = reference(pr, lab.s);
  for (auto [name, order, slack, base] : {std::tuple{"euler", 1.0, 0.15, 1e-3}, std::tuple{"rk4", 4.0, 0.3, 1e-2}}) {
    std::vector<double> errors;
    for (double dt : {base, base / 2, base / 4}) {
      IntegratorOptions o{1e-8, 0.0, 10000000};
      o.fixed_step = dt;
      const auto r = make_integrator(name, o)->integrate(pr, lab.s);
      ASSERT_TRUE(is_success(r.status)) << name << ": " << r.message;
      errors.push_back(relative_error(r, ref, lab.scale));
    }
    for (std::size_t i = 1; i < errors.size(); ++i) {
      const double observed = std::log2(errors[i - 1] / errors[i]);
      EXPECT_NEAR(observed, order, slack) << name << " errors " << errors[i - 1] << " -> " << errors[i];
    }
  }
}

TEST(Integrators, EventsComeAtTheReferenceTimesForEveryIntegrator) {
  // Settling (the lab sphere, inertial, until settled) and full immersion then the layer
  // bottom (a denser sphere sinking through a 0.1 m layer). The settling crossing is where
  // |h - h_eq| is 1e-3 of the motion: a depth error e moves it by about tau e / 1e-3, so the
  // 1e-6 accuracy of accurate() allows 1e-3 tau; the crossings of fixed depths (full
  // immersion, bottom) move by e / h', far less: 1e-5 of the time.
  Lab lab;
  auto settle = lab.s;
  settle.settle_tolerance = 1e-3;
  settle.t_end = 100.0 * lab.t_half;
  settle.t_end_is_cap = true;
  const auto heavy = scene("lab_experiment.toml", {"intruder.density=1100", "medium.layer_thickness=0.1"});
  const auto hp = make_parameters(heavy.scene);
  auto through = span(heavy.scene.intruder.initial_depth, 100.0, 0.05);
  through.bottom_depth = 0.1;
  for (const auto& e : integrator_registry()) {
    auto integ = e.make(accurate(e.name));
    {
      const SinkingProblem pr{first_supported(*integ, lab.p, lab.s), lab.p};
      if (integ->supports(pr, settle, nullptr)) {
        const auto r = integ->integrate(pr, settle), ref = reference(pr, settle);
        ASSERT_EQ(r.status, IntegrationStatus::settled) << e.name << ": " << r.message;
        EXPECT_NEAR(*r.t_settled, *ref.t_settled, 1e-3 * lab.p.tau) << e.name;
        EXPECT_DOUBLE_EQ(r.t_reached, *r.t_settled) << e.name;
      }
    }
    for (Model m : {Model::inertial, Model::overdamped}) {
      const SinkingProblem pr{m, hp};
      if (!integ->supports(pr, through, nullptr)) continue;
      const auto r = integ->integrate(pr, through), ref = reference(pr, through);
      ASSERT_EQ(r.status, IntegrationStatus::reached_bottom) << e.name << ": " << r.message;
      ASSERT_TRUE(r.t_full_immersion && r.t_bottom) << e.name;
      EXPECT_NEAR(*r.t_full_immersion, *ref.t_full_immersion, 1e-5 * *ref.t_full_immersion) << e.name;
      EXPECT_NEAR(*r.t_bottom, *ref.t_bottom, 1e-5 * *ref.t_bottom) << e.name;
      EXPECT_NEAR(r.h.back(), 0.1, 1e-6) << e.name;
    }
  }
}

TEST(Integrators, EulerPastItsStabilityLimitReportsFailureWithTheLimit) {
  Lab lab;
  auto coarse = lab.s;
  coarse.output_interval = lab.s.t_end;  // one output interval: the step is fixed_step itself
  const double two_m_over_alpha = 2.0 * lab.p.mass / lab.p.alpha;
  IntegratorOptions o;
  o.fixed_step = 1.5 * two_m_over_alpha;
  auto r = make_integrator("euler", o)->integrate({Model::inertial, lab.p}, coarse);
  EXPECT_EQ(r.status, IntegrationStatus::failed);
  EXPECT_NE(r.message.find("stability limit " + fmt(two_m_over_alpha)), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(fmt(o.fixed_step)), std::string::npos) << r.message;
  // Just inside the limit it runs (stable, if inaccurate).
  o.fixed_step = 0.9 * two_m_over_alpha;
  r = make_integrator("euler", o)->integrate({Model::inertial, lab.p}, coarse);
  EXPECT_TRUE(is_success(r.status)) << r.message;
  for (double h : r.h) EXPECT_TRUE(h > -0.04 && h < 0.08);
  // Overdamped: the limit is 2 / |J|, smallest where the waterline is widest on the way (h_eq).
  const double j = lab.p.g * lab.p.rho_eff * physics::waterline_area(lab.p.shape, *lab.p.h_eq) / lab.p.alpha;
  o.fixed_step = 1.2 * 2.0 / j;
  r = make_integrator("euler", o)->integrate({Model::overdamped, lab.p}, coarse);
  EXPECT_EQ(r.status, IntegrationStatus::failed);
  EXPECT_NE(r.message.find("2 / |J|"), std::string::npos) << r.message;
}

TEST(Integrators, FixedStepDivergenceStopsWithAStatusNotGarbage) {
  // RK4 past its own stability limit (about 2.8 / |lambda|): caught as the state leaves the
  // physical range, a failure with the time, never a NaN trajectory reported as success.
  Lab lab;
  auto coarse = lab.s;
  coarse.output_interval = lab.s.t_end;
  IntegratorOptions o;
  o.fixed_step = 3.0 * 2.0 * lab.p.mass / lab.p.alpha;
  const auto r = make_integrator("rk4", o)->integrate({Model::inertial, lab.p}, coarse);
  EXPECT_EQ(r.status, IntegrationStatus::failed);
  EXPECT_NE(r.message.find("diverged"), std::string::npos) << r.message;
  EXPECT_LT(r.t_reached, coarse.t_end);
}

TEST(Integrators, ImplicitMethodsSolveTheStiffestDragOfTheStiffnessChart) {
  // alpha x 1e5: m/alpha falls 1e5-fold and tau rises 1e5-fold, a stiffness ratio tau /
  // (m/alpha) of about 1e11. An explicit method would need t_end alpha / m, about 1e12 steps;
  // the implicit ones follow the slow motion (measured: cvode-bdf and gsl-msbdf a few hundred,
  // arkode-dirk about 18000, its error estimate on the slaved velocity keeps steps short):
  // under 50000 tells them from an explicit method by a factor 1e7. Reference: cvode-bdf at 1e-12.
  Lab lab;
  auto p = lab.p;
  p.alpha *= 1e5;
  p.tau = p.alpha / (p.beta * p.g * p.rho_eff);
  const SinkingProblem pr{Model::inertial, p};
  const auto s = span(lab.h0, 10.0 * p.tau * ln2, p.tau * ln2);
  const auto ref = reference(pr, s);
  ASSERT_EQ(ref.status, IntegrationStatus::reached_end) << ref.message;
  for (const char* name : {"cvode-bdf", "arkode-dirk", "gsl-msbdf"}) {
    const auto r = make_integrator(name, {1e-8, 0.0, 100000})->integrate(pr, s);
    ASSERT_EQ(r.status, IntegrationStatus::reached_end) << name << ": " << r.message;
    EXPECT_LT(relative_error(r, ref, lab.scale), 100 * 1e-8) << name;
    EXPECT_LT(r.stats.steps, 50000) << name;
  }
}

TEST(Integrators, AStepBudgetEndsInStepLimitWithTheTimeReached) {
  Lab lab;
  for (const auto& e : integrator_registry()) {
    if (e.name == "closed-form" || e.name == "exact-overdamped") continue;  // no steps
    IntegratorOptions o = accurate(e.name);
    o.max_steps = 10;
    const auto r = e.make(o)->integrate({Model::inertial, lab.p}, lab.s);
    EXPECT_EQ(r.status, IntegrationStatus::step_limit) << e.name << ": " << r.message;
    EXPECT_GT(r.t_reached, 0.0) << e.name;
    EXPECT_LT(r.t_reached, lab.s.t_end) << e.name;
    EXPECT_NE(r.message.find("t = " + fmt(r.t_reached)), std::string::npos) << e.name << ": " << r.message;
    EXPECT_DOUBLE_EQ(r.t.back(), r.t_reached) << e.name;
  }
}
