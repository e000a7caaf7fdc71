// Sinking dynamics against analytic limits: fixed points, the linearization, the box
// footing's exact solutions, convergence with rtol, and what rigid, dry, G.E.L. and
// sink-through scenes do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fixtures.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

using liquefy::test::scene;
using liquefy::test::span;

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST(Dynamics, EquilibriumIsAFixedPoint) {
  const auto lab = scene("lab_experiment.toml");
  const auto p = make_parameters(lab.scene);
  SundialsIntegrator cv({1e-10, 0.0, 100000});
  for (Model m : {Model::inertial, Model::overdamped, Model::linear}) {
    const auto r = cv.integrate({m, p}, span(*p.h_eq, 20.0 * p.tau, p.tau));
    ASSERT_TRUE(is_success(r.status));
    for (double h : r.h) EXPECT_NEAR(h, *p.h_eq, 1e-12) << model_names.name(m);
  }
}

TEST(Dynamics, NearEquilibriumTheOdesConvergeToTheirLinearization) {
  // Start eps (relative to the sphere's height) away from h_eq. The nonlinearity of V_im
  // makes the normalized trajectory x(t)/x0 depart from the linearized one by O(eps):
  // the overdamped ODE tends to exp(-t/tau), the inertial one to the damped oscillator
  // m x'' + alpha x' + g rho_eff beta x = 0. Each tenfold smaller eps must cut the
  // departure about tenfold (first order); we require at least 5x.
  const auto lab = scene("lab_experiment.toml");
  const auto p = make_parameters(lab.scene);
  const double H = physics::shape_height(p.shape);
  SundialsIntegrator cv({1e-12, 1e-18, 200000});
  const auto osc = DampedOscillator::make(p.mass, p.alpha, p.g * p.rho_eff * p.beta);
  for (Model m : {Model::overdamped, Model::inertial}) {
    std::vector<double> departures;
    for (double eps : {1e-2, 1e-3, 1e-4}) {
      const double x0 = -eps * H;  // above h_eq, sinking towards it
      const auto r = cv.integrate({m, p}, span(*p.h_eq + x0, 5.0 * p.tau, 0.05 * p.tau));
      ASSERT_TRUE(is_success(r.status));
      double dep = 0.0;
      for (std::size_t i = 0; i < r.t.size(); ++i) {
        const double lin = m == Model::overdamped ? std::exp(-r.t[i] / p.tau) : osc.ratio(r.t[i]);
        dep = std::max(dep, std::abs((r.h[i] - *p.h_eq) / x0 - lin));
      }
      departures.push_back(dep);
    }
    EXPECT_GT(departures[0] / departures[1], 5.0) << model_names.name(m);
    EXPECT_GT(departures[1] / departures[2], 5.0) << model_names.name(m);
    EXPECT_LT(departures[2], 1e-3) << model_names.name(m);
  }
}

TEST(Dynamics, BoxFootingOdeMatchesItsExactSolution) {
  const auto footing = scene("footing_on_sand.toml");
  const auto p = make_parameters(footing.scene);
  const double h0 = footing.scene.intruder.initial_depth;
  const double x0 = std::abs(*p.h_eq - h0);
  ClosedFormIntegrator exact({});
  for (Model m : {Model::overdamped, Model::inertial}) {
    ASSERT_TRUE(closed_form_is_exact({m, p})) << model_names.name(m);
    const auto s = span(h0, 20.0, 0.1);
    const auto ref = exact.integrate({m, p}, s);
    SundialsIntegrator cv({1e-9, 0.0, 100000});
    const auto r = cv.integrate({m, p}, s);
    ASSERT_EQ(r.t.size(), ref.t.size());
    // A BDF global error is a modest multiple of rtol; 100 rtol bounds it with room.
    EXPECT_LT(max_abs_diff(r.h, ref.h) / x0, 100 * 1e-9) << model_names.name(m);
  }
}

TEST(Dynamics, CvodeErrorFallsWithRtol) {
  const auto footing = scene("footing_on_sand.toml");
  const auto p = make_parameters(footing.scene);
  const auto s = span(footing.scene.intruder.initial_depth, 20.0, 0.1);
  const auto ref = ClosedFormIntegrator({}).integrate({Model::overdamped, p}, s);
  std::vector<double> errors;
  for (double rtol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    SundialsIntegrator cv({rtol, 0.0, 100000});
    errors.push_back(max_abs_diff(cv.integrate({Model::overdamped, p}, s).h, ref.h));
  }
  // Each hundredfold tighter rtol must buy at least a tenfold smaller error.
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], 0.1 * errors[i - 1]) << i;
}

TEST(Dynamics, SettlingTimeOfTheOverdampedBoxIsTauLnOneOverTol) {
  auto footing = scene("footing_on_sand.toml");
  footing.scene.shaking->duration.reset();  // shake until settled
  for (const char* integ : {"closed-form", "cvode-bdf"}) {
    auto opts = footing.solver;
    opts.model = "overdamped";
    opts.integrator = integ;
    // Near the end |h - h_eq| is 1e-3 of the way: atol = rtol x height must be far below
    // that for the crossing time to be sharp (time error ~ tau atol / |h - h_eq|).
    opts.integrator_options.rtol = 1e-11;
    const auto r = run_sink(footing.scene, opts);
    ASSERT_EQ(r.result.status, IntegrationStatus::settled) << integ;
    const double tau = r.drag_t_half / ln2;
    EXPECT_NEAR(*r.result.t_settled, tau * std::log(1.0 / opts.settle_tolerance), 1e-5 * tau) << integ;
    EXPECT_NEAR(std::abs(r.h_final - *r.h_eq), opts.settle_tolerance * std::abs(r.h0 - *r.h_eq),
                1e-5 * std::abs(r.h0 - *r.h_eq))
        << integ;
  }
}

TEST(Dynamics, FiniteShakingStopsTheSinkingAtTheDuration) {
  const auto footing = scene("footing_on_sand.toml");
  const auto r = run_sink(footing.scene, footing.solver);
  const double tau = r.drag_t_half / ln2;
  const double expected = *r.h_eq + (r.h0 - *r.h_eq) * std::exp(-*footing.scene.shaking->duration / tau);
  EXPECT_EQ(r.result.status, IntegrationStatus::reached_end);
  EXPECT_DOUBLE_EQ(r.t_end, *footing.scene.shaking->duration);
  EXPECT_NEAR(r.h_final, expected, 1e-12 * expected);
  EXPECT_NEAR(r.settlement, r.h_final - r.h0, 1e-15);
}

TEST(Dynamics, RigidScenesDoNotMove) {
  const auto lab = scene("lab_experiment.toml", {"shaking.amplitude=0.001"});
  const auto r = run_sink(lab.scene, lab.solver);
  EXPECT_EQ(r.regime, physics::Regime::rigid);
  EXPECT_FALSE(r.integrated);
  EXPECT_FALSE(r.choice.model);
  EXPECT_EQ(r.h_final, r.h0);
  EXPECT_EQ(r.settlement, 0.0);
}

TEST(Dynamics, DryScenesDoNotSink) {
  const auto lab = scene("lab_experiment.toml", {"medium.saturated=false", "shaking.amplitude=0.05"});
  const auto r = run_sink(lab.scene, lab.solver);
  EXPECT_EQ(r.regime, physics::Regime::gel);  // Gamma = 0.52 > mu = 0.48
  EXPECT_FALSE(r.integrated);
  EXPECT_EQ(r.settlement, 0.0);
}

TEST(Dynamics, GelScenesIntegrateAndSayTheyAreOutsideTheCalibration) {
  const auto dem = scene("paper_dem.toml", {"shaking.amplitude=0.001"});  // Gamma = 0.58
  const auto r = run_sink(dem.scene, dem.solver);
  EXPECT_EQ(r.regime, physics::Regime::gel);
  EXPECT_TRUE(r.integrated);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("outside the calibrated range"), std::string::npos);
}

TEST(Dynamics, DenserThanTheMediumSinksThroughAndSaysSo) {
  // Without a layer: it stops once fully immersed, and says when.
  auto lab = scene("lab_experiment.toml", {"intruder.density=1100"});
  auto r = run_sink(lab.scene, lab.solver);
  EXPECT_TRUE(r.sinks_through);
  EXPECT_FALSE(r.h_eq);
  EXPECT_FALSE(r.t_half);
  EXPECT_EQ(r.result.status, IntegrationStatus::fully_immersed);
  ASSERT_TRUE(r.result.t_full_immersion);
  EXPECT_NEAR(r.h_final, physics::shape_height(lab.scene.intruder.shape), 1e-9);
  // With a layer: it goes on sinking at full immersion and stops on the layer bottom.
  lab = scene("lab_experiment.toml", {"intruder.density=1100", "medium.layer_thickness=0.1"});
  r = run_sink(lab.scene, lab.solver);
  EXPECT_EQ(r.result.status, IntegrationStatus::reached_bottom);
  ASSERT_TRUE(r.result.t_full_immersion && r.result.t_bottom);
  EXPECT_LT(*r.result.t_full_immersion, *r.result.t_bottom);
  EXPECT_NEAR(r.h_final, 0.1, 1e-8);
  // Past full immersion the net force is constant: the overdamped speed there is exact.
  const auto p = make_parameters(lab.scene);
  const double v_terminal = p.g * (p.mass - p.rho_eff * p.volume) / p.alpha;
  EXPECT_NEAR(r.result.v.back(), v_terminal, 1e-3 * v_terminal);
}

TEST(Dynamics, DenserThanTheMediumAndAlreadyFullyImmersedStopsAtOnce) {
  // Without a layer bottom full immersion ends a sink-through run; starting there, it ends
  // at t = 0 (it used to sink on to the time cap).
  const auto lab = scene("lab_experiment.toml", {"intruder.density=1100", "intruder.immersed_fraction=1"});
  const auto r = run_sink(lab.scene, lab.solver);
  EXPECT_EQ(r.result.status, IntegrationStatus::fully_immersed);
  EXPECT_EQ(r.t_end, 0.0);
  EXPECT_EQ(r.h_final, r.h0);
}

TEST(Dynamics, AutoPicksTheCheapestModelThatAnswers) {
  struct Case {
    const char* scene;
    std::vector<std::string> sets;
    const char* model;
    const char* integrator;
  };
  const std::vector<Case> cases{
      {"lab_experiment.toml", {}, "inertial", "cvode-bdf"},                        // m/alpha = 5.5 % of t_half
      {"paper_dem.toml", {}, "overdamped", "cvode-bdf"},                           // m/alpha = 0.8 % of t_half
      {"footing_on_sand.toml", {}, "overdamped", "closed-form"},                   // box: exact
      {"footing_on_sand.toml", {"drag.constant=0.5"}, "inertial", "closed-form"},  // box, inertia, not oscillating
      {"footing_on_sand.toml", {"drag.constant=0.02"}, "inertial", "cvode-bdf"},   // box, underdamped
      {"lab_experiment.toml", {"shaking.amplitude=0.001"}, "none", "none"},        // rigid
  };
  for (const auto& c : cases) {
    const auto s = scene(c.scene, c.sets);
    const auto r = run_sink(s.scene, s.solver);
    EXPECT_EQ(r.choice.model ? std::string(model_names.name(*r.choice.model)) : "none", c.model) << c.scene;
    EXPECT_EQ(r.choice.integrator, c.integrator) << c.scene << " " << (c.sets.empty() ? "" : c.sets[0]);
    EXPECT_FALSE(r.choice.reason.empty());
  }
}

TEST(Dynamics, EveryRegisteredIntegratorSolvesTheLinearModel) {
  // A registered integrator without a passing solve of the exact exponential fails here.
  const auto dem = scene("paper_dem.toml");
  const auto p = make_parameters(dem.scene);
  const double h0 = dem.scene.intruder.initial_depth;
  const auto s = span(h0, 5.0, 0.05);
  for (const auto& e : integrator_registry()) {
    // The fixed-step methods take a step for about the same accuracy: Euler's error is
    // about dt / (2 tau) of the motion, RK4's (dt / tau)^4 / 100.
    IntegratorOptions o{1e-9, 0.0, 10000000};
    if (e.name == "euler") o.fixed_step = 1e-6;
    if (e.name == "rk4") o.fixed_step = 1e-3;
    auto integ = e.make(o);
    const auto r = integ->integrate({Model::linear, p}, s);
    ASSERT_TRUE(is_success(r.status)) << e.name;
    double err = 0.0;
    for (std::size_t i = 0; i < r.t.size(); ++i)
      err = std::max(err, std::abs(r.h[i] - (*p.h_eq + (h0 - *p.h_eq) * std::exp(-r.t[i] / p.tau))));
    EXPECT_LT(err / std::abs(*p.h_eq - h0), 1e-6) << e.name;
  }
}

TEST(Dynamics, ExplicitIntegratorThatCannotSolveIsAConfigError) {
  const auto lab = scene("lab_experiment.toml");
  auto opts = lab.solver;
  opts.model = "inertial";
  opts.integrator = "closed-form";  // a sphere has no closed form
  EXPECT_THROW(run_sink(lab.scene, opts), ConfigError);
  const auto heavy = scene("lab_experiment.toml", {"intruder.density=1100"});
  opts.model = "linear";
  opts.integrator = "auto";
  EXPECT_THROW(run_sink(heavy.scene, opts), ConfigError);  // no equilibrium to relax to
}

TEST(Dynamics, AnOvershootingIntruderIsNotSettledWhileItPassesHeq) {
  // At f = 2.5 Hz the lab sphere's inertia (m/alpha = 13 % of t_half) carries it past h_eq
  // nearly to full immersion, and it rises back over seconds. Settling must wait for that.
  auto lab = scene("lab_experiment.toml", {"shaking.frequency=2.5"});
  const auto r = run_sink(lab.scene, lab.solver);
  ASSERT_EQ(r.result.status, IntegrationStatus::settled);
  const double peak = *std::max_element(r.result.h.begin(), r.result.h.end());
  EXPECT_GT(peak, *r.h_eq + 0.5 * (physics::shape_height(lab.scene.intruder.shape) - *r.h_eq));
  EXPECT_LT(std::abs(r.h_final - *r.h_eq), 1.01 * lab.solver.settle_tolerance * std::abs(r.h0 - *r.h_eq));
  EXPECT_GT(*r.result.t_settled, 3.0 * *r.t_half);
}

TEST(Dynamics, RelaxationTimeIsDerivedFromTheDrag) {
  // tau = alpha / (beta g rho_eff) (eq. t12lettre), so the linear model relaxes at the rate
  // the drag coefficient sets, and its half-life is the drag law's.
  for (const char* name : {"lab_experiment.toml", "paper_dem.toml", "footing_on_sand.toml"}) {
    const auto s = scene(name);
    const auto p = make_parameters(s.scene);
    EXPECT_NEAR(p.tau, p.alpha / (p.beta * p.g * p.rho_eff), 1e-14 * p.tau) << name;
    EXPECT_NEAR(p.tau * ln2, physics::half_life(s.scene.drag, s.scene.shaking->pgv()), 1e-12 * p.tau) << name;
    EXPECT_EQ(p.g, standard_gravity);
  }
}

TEST(Dynamics, AutoFallsBackToCvodeWhenTheLayerBottomIsOnTheWay) {
  // The box's closed form is exact, but not with a layer bottom (2 m) above h_eq (2.81 m):
  // auto must integrate with CVODE and stop on the bottom, not refuse the scene.
  const auto footing = scene("footing_on_sand.toml", {"medium.layer_thickness=2"});
  const auto r = run_sink(footing.scene, footing.solver);
  EXPECT_EQ(r.choice.integrator, "cvode-bdf");
  EXPECT_NE(r.choice.reason.find("layer bottom"), std::string::npos) << r.choice.reason;
  EXPECT_EQ(r.result.status, IntegrationStatus::reached_bottom);
  EXPECT_NEAR(r.h_final, 2.0, 1e-8);
  // Only an explicit closed form fails, reported against where the user chose it.
  auto opts = footing.solver;
  opts.integrator = "closed-form";
  opts.integrator_origin = {"", "--integrator"};
  try {
    run_sink(footing.scene, opts);
    FAIL() << "an explicit closed form on this scene must be refused";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].key, "--integrator");
    EXPECT_NE(e.problems()[0].message.find("layer bottom"), std::string::npos) << e.what();
  }
  opts.integrator_origin = {"scene.toml:30:14", "solver.integrator"};
  try {
    run_sink(footing.scene, opts);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems()[0].where, "scene.toml:30:14");
    EXPECT_EQ(e.problems()[0].key, "solver.integrator");
  }
}

TEST(Dynamics, OptionProblemsAreKeyedByTheirSolverField) {
  const auto lab = scene("lab_experiment.toml");
  auto opts = lab.solver;
  opts.integrator_options.rtol = 0.0;
  opts.output_points = 2000000;
  opts.max_time_factor = 1e300;
  try {
    run_sink(lab.scene, opts);
    FAIL();
  } catch (const ConfigError& e) {
    std::vector<std::string> keys;
    for (const auto& p : e.problems()) keys.push_back(p.key);
    EXPECT_EQ(keys, (std::vector<std::string>{"solver.rtol", "solver.output_points", "solver.max_time_factor"}));
    for (const auto& p : e.problems()) EXPECT_EQ(p.message.rfind("= ", 0), 0u) << p.str();
  }
}

TEST(Dynamics, WithoutDurationTheTimeCapCoversAnInertialOscillation) {
  // The footing with a weak drag (C = 0.01 m): t_half = 0.024 s but the oscillation about
  // h_eq decays over 2 m/alpha = 17 s. A cap of 1000 t_half (24 s) stopped it mid-swing
  // and called that the end; the cap is max_time_factor x max(t_half, 2 m/alpha).
  auto footing = scene("footing_on_sand.toml", {"drag.constant=0.01"});
  footing.scene.shaking->duration.reset();
  auto r = run_sink(footing.scene, footing.solver);
  ASSERT_EQ(r.choice.model, Model::inertial);
  EXPECT_GT(2.0 * r.inertial_time, 100.0 * r.drag_t_half);
  EXPECT_EQ(r.result.status, IntegrationStatus::settled);
  EXPECT_GT(*r.result.t_settled, 1000.0 * r.drag_t_half);
  EXPECT_LT(std::abs(r.h_final - *r.h_eq), 1.01e-3 * std::abs(r.h0 - *r.h_eq));
  // A cap too short to settle is its own status, stated in the stop reason and a note.
  auto opts = footing.solver;
  opts.max_time_factor = 1.0;
  r = run_sink(footing.scene, opts);
  EXPECT_EQ(r.result.status, IntegrationStatus::time_cap);
  EXPECT_EQ(status_names.name(r.result.status), "time_cap");
  EXPECT_TRUE(is_success(r.result.status));
  EXPECT_NEAR(r.t_end, 2.0 * r.inertial_time, 1e-9 * r.t_end);
  EXPECT_NE(r.stop_reason.find("time cap"), std::string::npos) << r.stop_reason;
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(),
                          [](const std::string& n) { return n.find("time cap") != std::string::npos; }));
  // The closed form reports the cap alike: the footing's own drag (C = 2 m) is overdamped,
  // the cap 1 x t_half, and settling needs tau ln(1000) = 10 t_half.
  auto strong = scene("footing_on_sand.toml");
  strong.scene.shaking->duration.reset();
  r = run_sink(strong.scene, opts);
  EXPECT_EQ(r.choice.integrator, "closed-form");
  EXPECT_EQ(r.result.status, IntegrationStatus::time_cap);
  EXPECT_NEAR(r.t_end, r.drag_t_half, 1e-12 * r.t_end);
}

TEST(Dynamics, NeutralBuoyancyFloatsFullyImmersedWithoutNanOrEndlessRun) {
  // rho_B = rho_eff (lab: 1032.25): h_eq is the full height. The sphere's waterline closes
  // there (S(h_eq) = 0), so the drag would vanish: beta is floored and a note says the result
  // is unreliable. Every number stays finite and the run ends.
  for (const char* rho : {"1032.25", "1032.2500005", "1032.2499995"}) {
    const auto lab = scene("lab_experiment.toml", {std::string("intruder.density=") + rho});
    const auto r = run_sink(lab.scene, lab.solver);
    ASSERT_TRUE(r.h_eq) << rho;
    EXPECT_EQ(*r.h_eq, physics::shape_height(lab.scene.intruder.shape)) << rho;
    EXPECT_FALSE(r.sinks_through);
    EXPECT_TRUE(is_success(r.result.status)) << r.stop_reason;
    for (double x : {r.h_final, r.settlement, r.t_end, r.alpha, r.beta, *r.t_half, r.inertial_time})
      EXPECT_TRUE(std::isfinite(x)) << rho;
    EXPECT_GT(r.alpha, 0.0);
    for (double c : r.chi) ASSERT_TRUE(std::isfinite(c));
    EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(),
                            [](const std::string& n) { return n.find("unreliable") != std::string::npos; }));
  }
  // Just inside the light side, the waterline is open but tiny: noted too.
  const double rho_eff = physics::effective_density(scene("lab_experiment.toml").scene.medium);
  const auto near = scene("lab_experiment.toml", {"intruder.density=" + fmt(rho_eff * (1 - 1e-8), 17)});
  const auto r = run_sink(near.scene, near.solver);
  ASSERT_TRUE(r.h_eq);
  EXPECT_LT(*r.h_eq, 0.04);
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(),
                          [](const std::string& n) { return n.find("unreliable") != std::string::npos; }));
  // A box keeps its waterline B L up to its top: no note, and it relaxes to full immersion.
  const auto box = scene("footing_on_sand.toml", {"intruder.density=1990"});
  const auto b = run_sink(box.scene, box.solver);
  EXPECT_EQ(*b.h_eq, 14.0);
  EXPECT_EQ(b.beta, 12.0 * 20.0);
  EXPECT_TRUE(std::none_of(b.notes.begin(), b.notes.end(),
                           [](const std::string& n) { return n.find("unreliable") != std::string::npos; }));
  EXPECT_GT(b.h_final, b.h0);
  EXPECT_LE(b.h_final, 14.0);
}

TEST(Dynamics, ARisingIntruderRisesToItsEquilibrium) {
  // h0 > h_eq: the paper's disc released fully immersed (buoyancy exceeds its weight).
  auto dem = scene("paper_dem.toml", {"intruder.immersed_fraction=1"});
  dem.scene.shaking->duration.reset();
  auto r = run_sink(dem.scene, dem.solver);
  ASSERT_TRUE(r.h_eq);
  ASSERT_GT(r.h0, *r.h_eq);
  EXPECT_EQ(r.result.status, IntegrationStatus::settled);
  EXPECT_LT(r.settlement, 0.0);
  EXPECT_LT(std::abs(r.h_final - *r.h_eq), 1.01e-3 * (r.h0 - *r.h_eq));
  ASSERT_EQ(r.choice.model, Model::overdamped);
  for (std::size_t i = 1; i < r.result.h.size(); ++i) EXPECT_LE(r.result.h[i], r.result.h[i - 1]) << i;
  EXPECT_DOUBLE_EQ(r.chi.front(), 1.0);
  // chi weighs the depth by V_im: settled within 1e-3 of the way in h, within about
  // beta 1e-3 (h0 - h_eq) / (V_im(h0) - V_im(h_eq)) in chi.
  const auto& shape = dem.scene.intruder.shape;
  const double dv = physics::immersed_volume(shape, r.h0) - physics::immersed_volume(shape, *r.h_eq);
  EXPECT_NEAR(r.chi.back(), 0.0, 1.01e-3 * r.beta * (r.h0 - *r.h_eq) / dv);
  // The rising box: CVODE against the exact exponential.
  const auto footing = scene("footing_on_sand.toml", {"intruder.initial_depth=5"});
  const auto p = make_parameters(footing.scene);
  const auto s = span(5.0, 20.0, 0.1);
  const auto exact = ClosedFormIntegrator({}).integrate({Model::overdamped, p}, s);
  const auto cv = SundialsIntegrator({1e-9, 0.0, 100000}).integrate({Model::overdamped, p}, s);
  EXPECT_LT(max_abs_diff(cv.h, exact.h) / (5.0 - *p.h_eq), 100 * 1e-9);
  EXPECT_NEAR(exact.h.back(), *p.h_eq + (5.0 - *p.h_eq) * std::exp(-20.0 / p.tau), 1e-12);
  EXPECT_LT(exact.h.back(), 5.0);
}

TEST(Dynamics, UnderdampedBoxFollowsTheDampedOscillation) {
  // With C = 0.02 m the footing's drag is weak: alpha^2 < 4 m k, and the inertial ODE
  // m x'' + alpha x' + k x = 0 (x = h - h_eq, k = g rho_eff B L, from rest at x0) oscillates:
  //   x(t) / x0 = exp(-g t) (cos(w t) + (g / w) sin(w t)),  g = alpha / (2 m),
  //   w = sqrt(k / m - g^2).
  // The box stays inside [0, H] (h from 1.5 m to about 4.1 m), where V_im = B L h is linear
  // and this is the exact solution.
  const auto footing = scene("footing_on_sand.toml", {"drag.constant=0.02"});
  const auto p = make_parameters(footing.scene);
  const double k = p.g * p.rho_eff * footing.scene.intruder.shape.width * footing.scene.intruder.shape.length;
  const double gam = p.alpha / (2.0 * p.mass);
  ASSERT_LT(gam * gam, k / p.mass) << "not underdamped";
  const double w = std::sqrt(k / p.mass - gam * gam);
  const double h0 = footing.scene.intruder.initial_depth, x0 = h0 - *p.h_eq;
  const double period = 2.0 * pi / w;
  const auto s = span(h0, 5.0 * period, period / 50.0);
  auto max_error = [&](double rtol) {
    const auto r = SundialsIntegrator({rtol, 0.0, 1000000}).integrate({Model::inertial, p}, s);
    EXPECT_TRUE(is_success(r.status));
    double err = 0.0, lowest = h0, highest = h0;
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      const double t = r.t[i], e = std::exp(-gam * t);
      const double x = x0 * e * (std::cos(w * t) + gam / w * std::sin(w * t));
      const double v = -x0 * e * (w + gam * gam / w) * std::sin(w * t);  // x', zero at t = 0
      err = std::max({err, std::abs(r.h[i] - (*p.h_eq + x)) / std::abs(x0), std::abs(r.v[i] - v) / (std::abs(x0) * w)});
      lowest = std::min(lowest, r.h[i]), highest = std::max(highest, r.h[i]);
    }
    EXPECT_GT(highest, *p.h_eq + 0.5 * std::abs(x0)) << "it should overshoot h_eq";
    EXPECT_GT(lowest, 0.0);
    EXPECT_LT(highest, footing.scene.intruder.shape.height);
    return err;
  };
  // On an oscillation BDF's local errors add up as a phase error over the periods: the
  // global error is thousands of rtol here (4e-7 at rtol = 1e-10), but it must fall with
  // rtol, and at 1e-12 match the analytic solution to 1e-7 of the amplitude.
  const double e8 = max_error(1e-8), e10 = max_error(1e-10), e12 = max_error(1e-12);
  EXPECT_LT(e10, 0.1 * e8);
  EXPECT_LT(e12, 0.1 * e10);
  EXPECT_LT(e12, 1e-7);
  // The closed form refuses it (underdamped), so auto uses CVODE.
  std::string why;
  EXPECT_FALSE(ClosedFormIntegrator({}).supports({Model::inertial, p}, s, &why));
  EXPECT_NE(why.find("underdamped"), std::string::npos);
}
