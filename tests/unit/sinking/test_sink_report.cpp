// What run_sink reports beyond the final depth: the deepest point and full immersion, the
// settlement interval of an uncertain drag constant, and whether an accuracy bound holds for
// the integrator and step that actually ran.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/sink.hpp"

namespace {

const std::string lab = std::string(LIQUEFY_SOURCE_DIR) + "/models/lab_experiment.toml";

liquefy::sinking::SinkReport run(const std::vector<std::string>& sets) {
  const auto s = liquefy::io::load_scene(lab, sets);
  return liquefy::sinking::run_sink(s.scene, s.solver);
}

bool any_note(const liquefy::sinking::SinkReport& r, const std::string& needle) {
  for (const auto& n : r.notes)
    if (n.find(needle) != std::string::npos) return true;
  return false;
}

}  // namespace

// At 2 cm amplitude the lab sphere overshoots past full immersion (h = H = 0.04 m at about
// 0.11 s) to about 0.097 m, 5.7 cm under the surface, and rises back to h_eq = 0.039 m: h_max
// comes after the full immersion and is more than twice h_final, which alone hides it; both
// are in the summary.
TEST(SinkReport, HMaxAndFullImmersionAreReported) {
  const auto r = run({"shaking.amplitude=0.02"});
  ASSERT_TRUE(r.result.t_full_immersion);
  EXPECT_NEAR(*r.result.t_full_immersion, 0.11, 0.02);
  EXPECT_EQ(r.height, 0.04);
  EXPECT_GT(r.h_max, 2.0 * r.height);
  EXPECT_GT(r.t_h_max, *r.result.t_full_immersion);
  EXPECT_LT(r.h_final, 0.5 * r.h_max);
  const std::string text = r.summary();
  EXPECT_NE(text.find("h_max        "), std::string::npos) << text;
  EXPECT_NE(text.find("fully immersed, h = H = 0.04 m, at t = "), std::string::npos) << text;
}

// The peak of an overshoot that falls between output points is found on the Hermite
// interpolant: with 21 output points h_max agrees with a 20001-point run to 1e-4 of the motion;
// the time of a flat maximum is ill-conditioned (an error in h of e moves it by ~sqrt(e)): 3 %.
TEST(SinkReport, HMaxIsRefinedBetweenOutputPoints) {
  const auto coarse = run({"shaking.frequency=2.5", "solver.output_points=21"});
  const auto fine = run({"shaking.frequency=2.5", "solver.output_points=20001"});
  ASSERT_TRUE(coarse.h_eq);
  const double d = std::abs(*coarse.h_eq - coarse.h0);
  EXPECT_GT(fine.h_max, *fine.h_eq);  // an overshoot
  EXPECT_NEAR(coarse.h_max, fine.h_max, 1e-4 * d);
  EXPECT_NEAR(coarse.t_h_max, fine.t_h_max, 3e-2 * fine.t_h_max);
}

// A standard error of C gives the smallest and largest settlement at C -+ 2 s.e. and C: it
// brackets the settlement, is wider for a larger s.e., and is absent without one.
TEST(SinkReport, AStandardErrorOfCGivesASettlementInterval) {
  const auto none = run({"shaking.duration=0.5"});
  EXPECT_FALSE(none.settlement_low);
  EXPECT_FALSE(none.drag_constant_se);
  const auto r = run({"shaking.duration=0.5", "drag.constant_se=0.002"});
  ASSERT_TRUE(r.settlement_low && r.settlement_high);
  EXPECT_EQ(r.drag_constant, 0.02);
  EXPECT_EQ(r.drag_constant_se, 0.002);
  EXPECT_LT(*r.settlement_low, r.settlement);
  EXPECT_GT(*r.settlement_high, r.settlement);
  const auto wide = run({"shaking.duration=0.5", "drag.constant_se=0.005"});
  EXPECT_GT(*wide.settlement_high - *wide.settlement_low, *r.settlement_high - *r.settlement_low);
  EXPECT_NE(r.summary().find("interval     settlement "), std::string::npos) << r.summary();
  // C - 2 s.e. below zero: floored at 1e-9 m, and said.
  const auto floored = run({"shaking.duration=0.5", "drag.constant_se=0.02"});
  EXPECT_TRUE(floored.settlement_low);
  EXPECT_TRUE(any_note(floored, "low end of C is taken at 1e-09 m"));
}

// A measured interval of C (a calibration's bootstrap over seeds) replaces C -+ 2 s.e.: the
// settlement interval is the settlement at its two ends (runs at those C agree), even where an
// s.e. is given too; the summary says which interval it is.
TEST(SinkReport, AnIntervalOfCOverSeedsGivesTheSettlementInterval) {
  auto s = liquefy::io::load_scene(lab, {"shaking.duration=0.5", "drag.constant_se=0.0001"});
  s.scene.drag.constant_interval = std::pair{0.015, 0.03};
  const auto r = liquefy::sinking::run_sink(s.scene, s.solver);
  ASSERT_TRUE(r.settlement_low && r.settlement_high);
  const auto at_lo = run({"shaking.duration=0.5", "drag.constant=0.015"});
  const auto at_hi = run({"shaking.duration=0.5", "drag.constant=0.03"});
  const double lo = std::min({at_lo.settlement, at_hi.settlement, r.settlement});
  const double hi = std::max({at_lo.settlement, at_hi.settlement, r.settlement});
  EXPECT_NEAR(*r.settlement_low, lo, 1e-12);
  EXPECT_NEAR(*r.settlement_high, hi, 1e-12);
  EXPECT_GT(hi - lo, 0.0);
  EXPECT_NE(r.summary().find("C's 95 % interval over seeds"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("[0.015, 0.03] m (95 % over seeds)"), std::string::npos) << r.summary();
  // An interval of one point: C exact, the interval is the value.
  s.scene.drag.constant_interval = std::pair{0.02, 0.02};
  const auto exact = liquefy::sinking::run_sink(s.scene, s.solver);
  EXPECT_EQ(exact.settlement_low, exact.settlement);
}

// Explicit Euler at a 0.1 s step on the lab sphere: the ladder's inertial-ode bound
// (100 rtol h_scale / D) is that of an adaptive integrator, and Euler's measured error is
// 0.115: no bound is claimed, and the step, cut to the output interval, is reported.
TEST(SinkReport, AFixedStepIntegratorClaimsNoErrorBoundAndReportsItsStep) {
  const auto r = run({"solver.integrator=euler", "solver.fixed_step=0.1"});
  ASSERT_TRUE(liquefy::sinking::is_success(r.result.status)) << r.result.message;
  EXPECT_TRUE(r.choice.rung);
  EXPECT_FALSE(r.choice.bound);
  EXPECT_NE(r.choice.no_bound.find("fixed step"), std::string::npos) << r.choice.no_bound;
  ASSERT_TRUE(r.choice.fixed_step);
  EXPECT_LT(*r.choice.fixed_step, 0.1);
  EXPECT_TRUE(any_note(r, "solver.fixed_step = 0.1 s was cut to the output interval"));
  const std::string text = r.summary();
  EXPECT_NE(text.find("accuracy     no error bound: euler at a fixed step of "), std::string::npos) << text;
  EXPECT_EQ(text.find("<= tolerance"), std::string::npos) << text;
  // The adaptive default keeps its bound.
  const auto cvode = run({});
  EXPECT_TRUE(cvode.choice.bound);
  EXPECT_TRUE(cvode.choice.no_bound.empty());
  EXPECT_FALSE(cvode.choice.fixed_step);
}
