// Sinking dynamics against analytic limits: fixed points, the linearization, the box
// footing's exact solutions, convergence with rtol, and what rigid, dry, G.E.L. and
// sink-through scenes do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/cvode_integrator.hpp"
#include "liquefy/sinking/sink.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

io::LoadedScene scene(const char* name, const std::vector<std::string>& sets = {}) {
  return io::load_scene(std::string(LIQUEFY_SOURCE_DIR "/models/") + name, sets);
}

Schedule span(double h0, double t_end, double dt) {
  Schedule s;
  s.h0 = h0;
  s.t_end = t_end;
  s.output_interval = dt;
  return s;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST(Dynamics, EquilibriumIsAFixedPoint) {
  const auto lab = scene("lab_experiment.toml");
  const auto p = make_parameters(lab.scene);
  CvodeIntegrator cv({1e-10, 0.0, 100000});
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
  CvodeIntegrator cv({1e-12, 1e-18, 200000});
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
    CvodeIntegrator cv({1e-9, 0.0, 100000});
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
    CvodeIntegrator cv({rtol, 0.0, 100000});
    errors.push_back(max_abs_diff(cv.integrate({Model::overdamped, p}, s).h, ref.h));
  }
  // Each hundredfold tighter rtol must buy at least a tenfold smaller error.
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], 0.1 * errors[i - 1]) << i;
}

TEST(Dynamics, SettlingTimeOfTheOverdampedBoxIsTauLnOneOverTol) {
  auto footing = scene("footing_on_sand.toml", {"shaking.duration=1e9"});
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
                1e-5 * std::abs(r.h0 - *r.h_eq)) << integ;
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

TEST(Dynamics, AutoPicksTheCheapestModelThatAnswers) {
  struct Case {
    const char* scene;
    std::vector<std::string> sets;
    const char* model;
    const char* integrator;
  };
  const std::vector<Case> cases{
      {"lab_experiment.toml", {}, "inertial", "cvode-bdf"},          // m/alpha = 5.5 % of t_half
      {"paper_dem.toml", {}, "overdamped", "cvode-bdf"},             // m/alpha = 0.8 % of t_half
      {"footing_on_sand.toml", {}, "overdamped", "closed-form"},     // box: exact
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
    auto integ = e.make({1e-9, 0.0, 100000});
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
