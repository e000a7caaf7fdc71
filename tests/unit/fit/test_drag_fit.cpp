// The drag fitter: it recovers known parameters from synthetic trajectories made by the same
// ODE with noise (fixed seed), for each parameter combination; not converging is a status;
// an error inside the objective surfaces as itself; standard errors match the noise; an
// exponent from one PGV is reported unidentifiable; the model comparison picks the model
// that made the data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "lab_scene.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/fit/bootstrap.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "synthetic_run.hpp"

using namespace liquefy;
using namespace liquefy::fit;

namespace {

using liquefy::test::lab_base;
using liquefy::test::noise_sd;
using liquefy::test::synthetic_run;

std::vector<ReferenceRun> synthetic_runs(const DragModel& truth, sinking::Model model,
                                         std::vector<double> pgvs = {0.02, 0.035, 0.06, 0.1}) {
  std::vector<ReferenceRun> runs;
  std::uint64_t seed = 42;
  for (double pgv : pgvs) runs.push_back(synthetic_run(truth, pgv, model, seed++));
  return runs;
}

struct Combination {
  bool exponent, factor;
};

class Recovery : public ::testing::TestWithParam<Combination> {};

}  // namespace

// The truth is away from the initial values (C 0.02, n 1, factor 1), so the optimizer must move.
// Tolerances: with 4 runs x 201 points and noise 0.005 the standard errors come out well under
// 0.3 % for C, so 1 % is a real check that still never fails by chance; and 3 s.e. is the
// consistency of the error estimate with the actual error (fails 0.3 % of the time if right,
// always if the s.e. were ten times too small).
TEST_P(Recovery, RecoversKnownParametersFromNoisySyntheticRuns) {
  const auto c = GetParam();
  DragModel truth;
  truth.constant = 0.027;
  if (c.exponent) truth.pgv_exponent = 1.3;
  if (c.factor) truth.final_depth_factor = 0.9;
  const auto runs = synthetic_runs(truth, sinking::Model::inertial);
  FitOptions o;
  o.fit_exponent = c.exponent;
  o.fit_depth_factor = c.factor;
  o.leave_one_out = false;
  const auto r = fit_drag(runs, o);
  ASSERT_TRUE(r.converged()) << r.summary();
  auto check = [&](Parameter p, double want) {
    const auto* e = r.estimate(p);
    ASSERT_NE(e, nullptr);
    ASSERT_TRUE(e->fitted);
    ASSERT_TRUE(e->se) << r.summary();
    EXPECT_LT(std::abs(e->value - want), 0.01 * want) << parameter_names.name(p) << "\n" << r.summary();
    EXPECT_LT(std::abs(e->value - want), 3.0 * *e->se) << parameter_names.name(p) << "\n" << r.summary();
    EXPECT_GT(*e->se, 0.0);
  };
  check(Parameter::constant, truth.constant);
  if (c.exponent) check(Parameter::pgv_exponent, truth.pgv_exponent);
  if (c.factor) check(Parameter::final_depth_factor, truth.final_depth_factor);
  // The misfit is the noise: rms within 10 % of its s.d. (804 points: the rms scatters ~2.5 %).
  EXPECT_NEAR(r.rms_misfit, noise_sd, 0.1 * noise_sd) << r.summary();
}

INSTANTIATE_TEST_SUITE_P(Fit, Recovery,
                         ::testing::Values(Combination{false, false}, Combination{true, false},
                                           Combination{false, true}, Combination{true, true}),
                         [](const auto& param_info) {
                           return std::string("C") + (param_info.param.exponent ? "_n" : "") +
                                  (param_info.param.factor ? "_factor" : "");
                         });

TEST(Fit, StandardErrorScalesWithTheNoise) {
  // Ten times the noise, ten times the standard error (Gauss-Newton: s.e. proportional to s).
  DragModel truth;
  truth.constant = 0.027;
  FitOptions o;
  o.leave_one_out = false;
  o.model = sinking::Model::overdamped;
  std::vector<ReferenceRun> quiet{synthetic_run(truth, 0.03, o.model, 7, 0.001)};
  std::vector<ReferenceRun> loud{synthetic_run(truth, 0.03, o.model, 7, 0.01)};
  const auto a = fit_drag(quiet, o), b = fit_drag(loud, o);
  const double ratio = *b.estimate(Parameter::constant)->se / *a.estimate(Parameter::constant)->se;
  // The same noise draw scaled: the ratio is 10 up to the nonlinearity, a few per cent.
  EXPECT_NEAR(ratio, 10.0, 0.5) << a.summary() << b.summary();
}

TEST(Fit, MaxEvaluationsReachedIsAStatusNotACrash) {
  DragModel truth;
  truth.constant = 0.027;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.03});
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.method = FitMethod::nlopt;
  o.optimizer.max_evaluations = 3;
  o.leave_one_out = false;
  const auto r = fit_drag(runs, o);
  EXPECT_EQ(r.optimizer.status, OptimizeStatus::max_evaluations) << r.summary();
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.optimizer.evaluations, 3);
  EXPECT_NE(r.summary().find("did not converge"), std::string::npos) << r.summary();
  // Levenberg–Marquardt: one iteration from C = 0.02 does not reach 0.027.
  o.method = FitMethod::lm;
  o.least_squares.max_iterations = 1;
  const auto l = fit_drag(runs, o);
  EXPECT_EQ(l.optimizer.status, OptimizeStatus::max_evaluations) << l.summary();
  EXPECT_EQ(l.optimizer.iterations, 1) << l.summary();
  EXPECT_NE(l.summary().find("did not converge"), std::string::npos) << l.summary();
}

TEST(Fit, AnErrorInsideTheObjectiveSurfacesAsItsOriginalType) {
  struct Custom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  int calls = 0;
  const Objective f = [&](std::span<const double> x) -> double {
    if (++calls == 5) throw Custom("thrown at call 5");
    return (x[0] - 1.0) * (x[0] - 1.0);
  };
  for (const char* alg : {"LN_BOBYQA", "GN_DIRECT_L", "LD_LBFGS"}) {
    calls = 0;
    OptimizerOptions o;
    o.algorithm = alg;
    EXPECT_THROW(minimize(f, {0.0}, {-5.0}, {5.0}, {0.5}, o), Custom) << alg;
    EXPECT_EQ(calls, 5) << alg << ": the optimizer went on after the error";
  }
  // And through the fitter: an integrator allowed 2 steps fails, as a NumericalError.
  DragModel truth;
  const auto runs = synthetic_runs(truth, sinking::Model::inertial, {0.03});
  FitOptions o;
  o.integrator.max_steps = 2;
  EXPECT_THROW(fit_drag(runs, o), NumericalError);
}

TEST(Fit, GlobalAlgorithmsArePolishedLocally) {
  DragModel truth;
  truth.constant = 0.027;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.03, 0.06});
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.leave_one_out = false;
  o.constant = {0.02, 0.005, 0.1};
  o.method = FitMethod::nlopt;
  for (const char* alg : {"GN_DIRECT_L", "GN_CRS2_LM"}) {
    o.optimizer.algorithm = alg;
    const auto r = fit_drag(runs, o);
    EXPECT_EQ(r.optimizer.algorithm, std::string(alg) + " + LN_BOBYQA");
    EXPECT_TRUE(r.converged()) << r.summary();
    EXPECT_LT(std::abs(r.drag.constant - truth.constant), 0.01 * truth.constant) << r.summary();
  }
}

TEST(Fit, ExponentFromOnePgvIsUnidentifiable) {
  DragModel truth;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.03, 0.03});
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.fit_exponent = true;
  o.leave_one_out = false;
  const auto r = fit_drag(runs, o);
  EXPECT_FALSE(r.estimate(Parameter::pgv_exponent)->identifiable) << r.summary();
  EXPECT_FALSE(r.estimate(Parameter::pgv_exponent)->se);
  EXPECT_NE(r.summary().find("not identifiable"), std::string::npos);
}

// The identifiability test must not depend on a parameter's size: an exponent near zero,
// measured from runs at three PGVs, is as well constrained as any. (The columns were once
// scaled by |x| alone: here, with a factor per run, n ~ 0.02 looked like a null direction.)
TEST(Fit, AnExponentNearZeroFromSeveralPgvsIsIdentifiable) {
  DragModel truth;
  truth.pgv_exponent = 0.001;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.01, 0.03, 0.1});
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.fit_exponent = true;
  o.depth_factor_per_run = true;
  o.leave_one_out = false;
  o.pgv_exponent = {0.5, 1e-3, 5.0};
  const auto r = fit_drag(runs, o);
  const auto* n = r.estimate(Parameter::pgv_exponent);
  ASSERT_TRUE(n);
  EXPECT_TRUE(n->identifiable) << r.summary();
  ASSERT_TRUE(n->se) << r.summary();
  EXPECT_GT(*n->se, 0.0);
  EXPECT_LT(std::abs(n->value - truth.pgv_exponent), 4.0 * *n->se) << r.summary();
}

TEST(Fit, LeaveOneOutAndHalfLifeCrossCheck) {
  DragModel truth;
  truth.constant = 0.027;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.02, 0.04, 0.08});
  FitOptions o;
  o.model = sinking::Model::overdamped;
  const auto r = fit_drag(runs, o);
  ASSERT_EQ(r.leave_one_out.size(), 3u);
  for (const auto& l : r.leave_one_out) {
    EXPECT_LT(std::abs(l.constant - truth.constant), 0.01 * truth.constant);
    // The held-out run is predicted to its noise level.
    EXPECT_LT(l.held_out_rms, 1.3 * noise_sd);
  }
  // The synthetic runs carry their exact half-lives: median(t_half PGV) = C for n = 1.
  ASSERT_TRUE(r.median_thalf_pgv);
  EXPECT_NEAR(*r.median_thalf_pgv, truth.constant, 1e-12);
  EXPECT_NE(r.summary().find("leave-one-out"), std::string::npos);
  EXPECT_NE(r.summary().find("cross-check"), std::string::npos);
}

TEST(Fit, ModelComparisonPrefersTheModelThatMadeTheData) {
  DragModel truth;
  truth.constant = 0.027;
  const auto runs = synthetic_runs(truth, sinking::Model::inertial, {0.03, 0.06});
  FitOptions o;
  const auto scores = compare_models(runs, o);
  // Each model by each optimizer: inertial lm, nlopt, overdamped lm, nlopt, linear lm, nlopt.
  ASSERT_EQ(scores.size(), 6u);
  for (const auto& s : scores) ASSERT_TRUE(s.error.empty()) << s.error;
  for (std::size_t m = 0; m < 3; ++m) {
    EXPECT_EQ(scores[2 * m].method, FitMethod::lm);
    EXPECT_EQ(scores[2 * m + 1].method, FitMethod::nlopt);
    // The two optimizers find the same minimum: AIC within 0.01 (n ln RSS: RSS to 1e-5 of itself).
    EXPECT_NEAR(scores[2 * m].aic, scores[2 * m + 1].aic, 0.01) << comparison_table(scores);
  }
  EXPECT_LT(scores[0].aic, scores[2].aic - 10.0) << comparison_table(scores);
  EXPECT_LT(scores[0].aic, scores[4].aic - 10.0) << comparison_table(scores);
  EXPECT_NE(comparison_table(scores).find("<- best"), std::string::npos);
  // NLopt from the start values too: an independent search finds the same minimum.
  o.compare_nlopt_from_start = true;
  const auto independent = compare_models(runs, o);
  ASSERT_EQ(independent.size(), 6u);
  for (std::size_t m = 0; m < 3; ++m) {
    EXPECT_TRUE(scores[2 * m + 1].from_optimum);
    EXPECT_FALSE(independent[2 * m + 1].from_optimum);
    EXPECT_NEAR(independent[2 * m + 1].aic, scores[2 * m].aic, 0.01) << comparison_table(independent);
  }
}

TEST(Fit, RunSceneNamesTheFileAndKeyOfMissingMetadata) {
  analysis::Trajectory t;
  t.source = "runs/a.csv";
  t.header.source = t.source;
  t.header.pgv = 0.03, t.header.frequency = 2.0, t.header.h0 = 0.0086;
  try {
    run_scene(lab_base(), t);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems().at(0).where, "runs/a.csv");
    EXPECT_EQ(e.problems().at(0).key, "bed.porosity");
  }
  // A porosity out of range is the reader's problem (io/run_header.hpp), at its header line:
  // the range is checked once, where the header is read.
  {
    std::istringstream in(
        "# liquefy 0.1.0 dem trajectory of the intruder\n"
        "# shaking: frequency_Hz = 2, pgv_m_s = 0.03\n# bed: porosity = 1.2\nt_s,h_m,chi\n0,0.0086,1\n");
    try {
      io::parse_trajectory_csv(in, "runs/a.csv");
      FAIL() << "no error";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.problems().at(0).where, "runs/a.csv:3");
      EXPECT_NE(std::string(e.what()).find("= 1.2 violates 0 < bed.porosity < 1"), std::string::npos) << e.what();
    }
  }
  // h0 outside the intruder is the fit's own check: it depends on the scene's intruder.
  t.header.porosity = 0.3;
  t.header.h0 = 0.5;
  try {
    run_scene(lab_base(), t);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems().at(0).key, "intruder.h0_m");
    EXPECT_NE(std::string(e.what()).find("violates 0 <= intruder.h0_m <= 0.04"), std::string::npos) << e.what();
  }
  t.header.h0 = 0.0086;
  // The frequency from Gamma when the header gives no frequency: PGA = Gamma g = PGV omega.
  t.header.frequency.reset();
  t.header.gamma = 0.03 * 2 * pi * 2 / standard_gravity;
  const auto s = run_scene(lab_base(), t);
  EXPECT_NEAR(s.shaking->frequency, 2.0, 1e-12);
  EXPECT_NEAR(s.shaking->pgv(), 0.03, 1e-15);
  EXPECT_DOUBLE_EQ(s.medium.porosity, 0.3);
}

TEST(Fit, OptionsProblemsNameTheField) {
  FitOptions o;
  o.constant = {0.5, 0.01, 0.1};
  o.optimizer.algorithm = "NOPE";
  o.optimizer.max_evaluations = 0;
  o.pgv_exponent.lower = 0.0;  // below its 1e-3
  const auto ps = o.problems();
  ASSERT_EQ(ps.size(), 4u);
  std::vector<std::string> keys;
  for (const auto& p : ps) keys.push_back(p.key);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "constant.initial"), keys.end()) << ps[0].str();
  EXPECT_NE(std::find(keys.begin(), keys.end(), "pgv_exponent.bounds"), keys.end());
  DragModel truth;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.03});
  EXPECT_THROW(fit_drag(runs, o), ConfigError);
}

namespace {

// Runs that level off at different depths, as the DEM runs do (the plateau depends on the
// shaking): run i has final-depth factor factors[i], all the same C.
std::vector<ReferenceRun> runs_with_factors(double constant, const std::vector<double>& pgvs,
                                            const std::vector<double>& factors, sinking::Model model,
                                            int points = 201) {
  std::vector<ReferenceRun> runs;
  for (std::size_t i = 0; i < pgvs.size(); ++i) {
    DragModel truth;
    truth.constant = constant;
    truth.final_depth_factor = factors[i];
    runs.push_back(synthetic_run(truth, pgvs[i], model, 100 + i, noise_sd, points));
  }
  return runs;
}

}  // namespace

// The shared-factor fit cannot match three plateaus (0.6, 0.75, 0.9) and C absorbs the
// mismatch; a factor per run recovers C to 1 % (its s.e. is ~0.3 % here) and each run's
// factor, and the held-out run of the leave-one-out gets its own factor.
TEST(Fit, DepthFactorPerRunRecoversCAndEachRunsFactor) {
  const double c = 0.027;
  const std::vector<double> factors{0.6, 0.75, 0.9};
  const auto runs = runs_with_factors(c, {0.02, 0.035, 0.06}, factors, sinking::Model::overdamped);
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.depth_factor_per_run = true;
  const auto r = fit_drag(runs, o);
  ASSERT_TRUE(r.converged()) << r.summary();
  EXPECT_LT(std::abs(r.drag.constant - c), 0.01 * c) << r.summary();
  ASSERT_TRUE(r.estimate(Parameter::constant)->se) << r.summary();
  EXPECT_LT(std::abs(r.drag.constant - c), 3.0 * *r.estimate(Parameter::constant)->se) << r.summary();
  EXPECT_EQ(r.free_parameters, 4);
  ASSERT_EQ(r.runs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& rf = r.runs[i];
    EXPECT_LT(std::abs(rf.final_depth_factor - factors[i]), 0.01 * factors[i]) << rf.name << "\n" << r.summary();
    ASSERT_TRUE(rf.final_depth_factor_se) << r.summary();
    EXPECT_GT(*rf.final_depth_factor_se, 0.0);
    EXPECT_LT(std::abs(rf.final_depth_factor - factors[i]), 3.0 * *rf.final_depth_factor_se) << rf.name << "\n"
                                                                                             << r.summary();
  }
  EXPECT_DOUBLE_EQ(r.drag.final_depth_factor, r.runs[1].final_depth_factor);  // the median of three
  EXPECT_NEAR(r.rms_misfit, noise_sd, 0.1 * noise_sd) << r.summary();
  EXPECT_NE(r.summary().find("h_inf/h_iso"), std::string::npos) << r.summary();
  ASSERT_EQ(r.leave_one_out.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& l = r.leave_one_out[i];
    ASSERT_TRUE(l.held_out_factor);
    EXPECT_LT(std::abs(*l.held_out_factor - factors[i]), 0.02 * factors[i]) << r.summary();
    EXPECT_LT(std::abs(l.constant - c), 0.02 * c) << r.summary();
    EXPECT_LT(l.held_out_rms, 1.3 * noise_sd) << r.summary();
  }

  // The shared factor: measurably worse, C off by more than the per-run fit's and the misfit
  // well above the noise.
  FitOptions shared = o;
  shared.depth_factor_per_run = false;
  shared.fit_depth_factor = true;
  shared.leave_one_out = false;
  const auto s = fit_drag(runs, shared);
  EXPECT_GT(std::abs(s.drag.constant - c), 3.0 * std::abs(r.drag.constant - c)) << s.summary() << r.summary();
  EXPECT_GT(s.rms_misfit, 2.0 * r.rms_misfit) << s.summary();
}

// The runs' models are evaluated side by side (FitOptions::threads); each run's state is its
// own and the sums run in run order, so the fit is the same bit for bit at any thread count,
// for Levenberg–Marquardt (residuals) and NLopt (the objective) alike.
TEST(Fit, TheThreadCountDoesNotChangeTheFit) {
  const auto runs =
      runs_with_factors(0.027, {0.02, 0.035, 0.06, 0.1}, {0.6, 0.75, 0.9, 0.8}, sinking::Model::overdamped);
  for (auto method : {FitMethod::lm, FitMethod::nlopt}) {
    FitOptions o;
    o.model = sinking::Model::overdamped;
    o.depth_factor_per_run = true;
    o.method = method;
    o.threads = 1;
    const auto one = fit_drag(runs, o);
    o.threads = 3;
    const auto three = fit_drag(runs, o);
    SCOPED_TRACE(fit_method_names.name(method));
    EXPECT_EQ(one.drag.constant, three.drag.constant);
    EXPECT_EQ(one.objective, three.objective);
    EXPECT_EQ(one.optimizer.evaluations, three.optimizer.evaluations);
    ASSERT_EQ(one.leave_one_out.size(), three.leave_one_out.size());
    for (std::size_t i = 0; i < one.leave_one_out.size(); ++i)
      EXPECT_EQ(one.leave_one_out[i].constant, three.leave_one_out[i].constant);
  }
  FitOptions bad;
  bad.threads = -1;
  EXPECT_FALSE(bad.problems().empty());
}

// BOBYQA's budget: with 15 runs there are 16 parameters (2k + 1 = 33 evaluations before its
// first step); the default max_evaluations must still end converged.
TEST(Fit, DepthFactorPerRunConvergesForFifteenRunsWithinTheDefaultEvaluations) {
  std::vector<double> pgvs, factors;
  for (int i = 0; i < 15; ++i) {
    pgvs.push_back(0.02 + 0.005 * i);
    factors.push_back(0.6 + 0.02 * i);
  }
  const auto runs = runs_with_factors(0.027, pgvs, factors, sinking::Model::overdamped, 101);
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.depth_factor_per_run = true;
  o.leave_one_out = false;
  o.method = FitMethod::nlopt;
  const auto r = fit_drag(runs, o);
  EXPECT_TRUE(r.converged()) << r.summary();
  EXPECT_LT(r.optimizer.evaluations, FitOptions{}.optimizer.max_evaluations / 2) << r.summary();
  EXPECT_LT(std::abs(r.drag.constant - 0.027), 0.01 * 0.027) << r.summary();
  // Levenberg–Marquardt on the exact Jacobian: the same C, in a small fraction of the
  // evaluations (each a solve of every run whose factor moved).
  o.method = FitMethod::lm;
  const auto l = fit_drag(runs, o);
  EXPECT_TRUE(l.converged()) << l.summary();
  EXPECT_LT(std::abs(l.drag.constant - 0.027), 0.01 * 0.027) << l.summary();
  EXPECT_LT(10 * l.optimizer.evaluations, r.optimizer.evaluations) << l.summary() << r.summary();
  std::cout << "15 runs, factor per run: " << r.optimizer.evaluations << " evaluations (BOBYQA), "
            << l.optimizer.evaluations << " (Levenberg-Marquardt)\n";
}

// The leave-one-out from one profile of C (fit_drag) gives, run by run, what a fit of the
// other runs gives from its own cold start. Runs of different C make the C's left out differ
// (by up to 10 % here). Refits from the fit's optimum, the other way, agree to their stop.
TEST(Fit, ProfileLeaveOneOutEqualsFitsWithoutEachRun) {
  const std::vector<double> pgvs{0.02, 0.035, 0.06, 0.1}, constants{0.022, 0.03, 0.026, 0.034},
      factors{0.6, 0.75, 0.9, 0.8};
  std::vector<ReferenceRun> runs;
  for (std::size_t i = 0; i < pgvs.size(); ++i) {
    DragModel truth;
    truth.constant = constants[i];
    truth.final_depth_factor = factors[i];
    // Runs of different lengths: each run's misfit is its mean square, as the fit's objective.
    runs.push_back(
        synthetic_run(truth, pgvs[i], sinking::Model::overdamped, 200 + i, noise_sd, 151 + 50 * static_cast<int>(i)));
  }
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.depth_factor_per_run = true;
  const auto r = fit_drag(runs, o);
  EXPECT_GT(r.leave_one_out_profile_points, 0) << r.summary();
  ASSERT_EQ(r.leave_one_out.size(), runs.size());
  double lo = INFINITY, hi = 0.0;
  for (std::size_t q = 0; q < runs.size(); ++q) {
    std::vector<ReferenceRun> rest;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (i != q) rest.push_back(runs[i]);
    FitOptions without = o;
    without.leave_one_out = false;
    const auto f = fit_drag(rest, without);
    EXPECT_NEAR(r.leave_one_out[q].constant, f.drag.constant, 1e-8 * f.drag.constant)
        << q;  // measured 1.5e-10 - 3.4e-9
    lo = std::min(lo, f.drag.constant), hi = std::max(hi, f.drag.constant);
  }
  EXPECT_GT(hi / lo, 1.05);  // the runs disagree: the test tells the C's apart
  o.leave_one_out_profile = false;
  const auto refits = fit_drag(runs, o);
  EXPECT_EQ(refits.leave_one_out_profile_points, 0);
  for (std::size_t q = 0; q < runs.size(); ++q)
    EXPECT_NEAR(refits.leave_one_out[q].constant, r.leave_one_out[q].constant, 1e-4 * r.drag.constant) << q;
  // n fitted too: two shared parameters, no profile of C alone.
  o.leave_one_out_profile = true;
  o.fit_exponent = true;
  EXPECT_EQ(fit_drag(runs, o).leave_one_out_profile_points, 0);
}

// A run whose factor sits at a bound has a profile with a kink the interpolation cannot
// follow: the leave-one-out then refits, run by run.
TEST(Fit, ProfileLeaveOneOutFallsBackToRefitsAtAFactorsBound) {
  const auto runs = runs_with_factors(0.027, {0.02, 0.035, 0.06}, {0.6, 0.75, 0.9}, sinking::Model::overdamped);
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.depth_factor_per_run = true;
  o.final_depth_factor = {0.8, 0.65, 1.5};  // the first run's 0.6 lies below
  const auto r = fit_drag(runs, o);
  EXPECT_NEAR(r.runs[0].final_depth_factor, 0.65, 1e-6) << r.summary();
  EXPECT_EQ(r.leave_one_out_profile_points, 0) << r.summary();
  o.leave_one_out_profile = false;  // what the fallback must have done: the refits, bit for bit
  const auto refits = fit_drag(runs, o);
  ASSERT_EQ(r.leave_one_out.size(), 3u);
  ASSERT_EQ(refits.leave_one_out.size(), 3u);
  for (std::size_t q = 0; q < 3; ++q) {
    EXPECT_EQ(r.leave_one_out[q].constant, refits.leave_one_out[q].constant) << q;
    EXPECT_EQ(r.leave_one_out[q].evaluations, refits.leave_one_out[q].evaluations) << q;
  }
}

TEST(Fit, DepthFactorPerRunIsExclusiveWithASharedFactor) {
  FitOptions o;
  o.fit_depth_factor = true;
  o.depth_factor_per_run = true;
  const auto ps = o.problems();
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].key, "depth_factor_per_run") << ps[0].str();
  EXPECT_NE(ps[0].message.find("fit_depth_factor"), std::string::npos) << ps[0].str();
  DragModel truth;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.03});
  EXPECT_THROW(fit_drag(runs, o), ConfigError);
  o.fit_depth_factor = false;
  EXPECT_TRUE(o.problems().empty());
}

TEST(Fit, DefaultBudgetCoversAFactorPerRunOfFifteenRuns) {
  // ~135 evaluations per parameter on the DEM runs, 17 parameters for 15 runs with n.
  EXPECT_GE(FitOptions{}.optimizer.max_evaluations, 135 * 17 * 2);
}

// The time-scale shortcut: under the overdamped and linear models C and n set only the time
// scale, so one solve at a reference C answers any C. It must equal a direct solve (the
// sinking registry's integrator at C itself) to the integrators' tolerance: both integrate at
// rtol 1e-9 (h to ~4e-11 m on this 40 mm sphere, chi to ~1e-8 over the ~8 mm it sinks), the
// registry's output is interpolated from its 1000 points per run by cubic Hermite (~1e-8 here),
// the reference's from 4000; 1e-6 leaves room and still fails for any wrong scaling (C off by
// 1e-4 moves chi by ~1e-5 here).
TEST(Fit, RescaledSolveEqualsDirectSolves) {
  const double pgv = 0.03;
  for (auto model : {sinking::Model::overdamped, sinking::Model::linear}) {
    for (double factor : {1.0, 0.8}) {
      DragModel reference;
      reference.constant = 0.027;
      reference.final_depth_factor = factor;
      auto run = synthetic_run(reference, pgv, model, 1, 0.0, 301);
      for (double c : {0.02, 0.027, 0.05, 0.11}) {
        for (double n : {1.0, 1.4}) {
          DragModel d = reference;
          d.constant = c;
          d.pgv_exponent = n;
          const auto fast = model_response(run, d, model, reference);
          const auto direct = model_chi(run, d, model);
          // One reference solve answers every C and n whose run end falls within its span (1.5
          // times the run at the reference time scale, re-solved when it would be coarser than
          // a sixth of it): here C from 0.02 to 0.05 m at n = 1.
          if (n == 1.0 && c <= 0.05)
            EXPECT_EQ(fast.solves, 1) << "C " << c;
          else
            EXPECT_LE(fast.solves, 2) << "C " << c << " n " << n;
          double worst = 0.0;
          for (std::size_t q = 0; q < direct.size(); ++q) worst = std::max(worst, std::abs(fast.chi[q] - direct[q]));
          EXPECT_LT(worst, 1e-6) << sinking::model_names.name(model) << " factor " << factor << " C " << c << " n "
                                 << n;
        }
      }
    }
  }
}

// The derivatives (rescaling for C and n, forward sensitivities for the factor and for the
// inertial model) against central differences of direct solves. The differences' own error
// is ~(step)^2 relative plus the integration noise over the step, ~1e-9 / 1e-4: 1e-4 of the
// largest derivative bounds both and fails for a wrong sign, factor or chain rule.
// 4001 points: a run long enough that the inertial model is solved on its graded grid and
// interpolated (run_model.hpp). At every 4th time its chi is also the chi of a 1001-point run
// of those times, which is solved at its own times: to 1e-9 (measured 2.6e-11). model_chi, the
// registry's integrator at 1000 uniform outputs, is no reference there: its Hermite across the
// first 5 ms misses the inertial start by 8e-6.
TEST(Fit, SensitivitiesEqualCentralDifferencesOfDirectSolves) {
  const double pgv = 0.03;
  for (int points : {301, 4001})
    for (auto model : {sinking::Model::inertial, sinking::Model::overdamped, sinking::Model::linear}) {
      SCOPED_TRACE(std::to_string(points) + " points");
      DragModel d;
      d.constant = 0.027;
      d.pgv_exponent = 1.2;
      d.final_depth_factor = 0.85;
      auto run = synthetic_run(d, pgv, model, 1, 0.0, points);
      const auto r = model_response(run, d, model, d);
      sinking::IntegratorOptions tight{1e-11, 0.0, 1000000};
      if (points > 301) {
        auto every4 = run;
        every4.trajectory.t.clear();
        every4.trajectory.chi.clear();
        for (std::size_t q = 0; q < run.trajectory.t.size(); q += 4) {
          every4.trajectory.t.push_back(run.trajectory.t[q]);
          every4.trajectory.chi.push_back(run.trajectory.chi[q]);
        }
        const auto own = model_response(every4, d, model, d);
        double chi_error = 0.0;
        for (std::size_t k = 0; k < own.chi.size(); ++k)
          chi_error = std::max(chi_error, std::abs(r.chi[4 * k] - own.chi[k]));
        EXPECT_LT(chi_error, 1e-9) << sinking::model_names.name(model);
      }
      auto difference = [&](double DragModel::*field) {
        const double h = 1e-4 * d.*field;
        DragModel up = d, down = d;
        up.*field += h;
        down.*field -= h;
        const auto a = model_chi(run, up, model, tight), b = model_chi(run, down, model, tight);
        std::vector<double> out(a.size());
        for (std::size_t q = 0; q < a.size(); ++q) out[q] = (a[q] - b[q]) / (2 * h);
        return out;
      };
      auto compare = [&](const std::vector<double>& exact, const std::vector<double>& numeric, const char* what) {
        ASSERT_EQ(exact.size(), numeric.size());
        double scale = 0.0, worst = 0.0;
        for (std::size_t q = 0; q < exact.size(); ++q) {
          scale = std::max(scale, std::abs(numeric[q]));
          worst = std::max(worst, std::abs(exact[q] - numeric[q]));
        }
        EXPECT_GT(scale, 0.0) << what;
        EXPECT_LT(worst, 1e-4 * scale) << sinking::model_names.name(model) << " d chi / d " << what << ": worst "
                                       << worst << " of " << scale;
      };
      compare(r.d_constant, difference(&DragModel::constant), "C");
      compare(r.d_exponent, difference(&DragModel::pgv_exponent), "n");
      compare(r.d_factor, difference(&DragModel::final_depth_factor), "factor");
    }
}

// The Gauss-Newton standard errors with a factor per run, which fit_drag accumulates over each
// row's nonzero columns (C and its own run's factor), against the sandwich sigma2 A^-1 B A^-1
// computed densely here (A = J^T W J, B = J^T W^2 J over all k = 1 + runs columns) from
// model_response's derivatives at the fitted optimum. Three runs of different lengths, so the
// weights 1/N_r differ and B is not a multiple of A. A cross term lost or doubled in the
// accumulation moves the errors by far more than the 1e-5 allowed (the integrators' rtol
// differ by a decade, 1e-6 of the errors).
TEST(Fit, StandardErrorsWithAFactorPerRunEqualTheDenseSandwich) {
  DragModel truth;
  truth.constant = 0.027;
  truth.final_depth_factor = 0.8;
  std::vector<ReferenceRun> runs;
  const int points[] = {151, 201, 301};
  const double pgvs[] = {0.02, 0.04, 0.07};
  for (int r = 0; r < 3; ++r)
    runs.push_back(synthetic_run(truth, pgvs[r], sinking::Model::overdamped, 30 + r, noise_sd, points[r]));
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.leave_one_out = false;
  o.depth_factor_per_run = true;
  o.final_depth_factor = {1.0, 0.3, 1.5};
  const auto fit = fit_drag(runs, o);
  ASSERT_TRUE(fit.converged()) << fit.summary();
  const std::size_t k = 1 + runs.size();
  std::vector<double> a(k * k), b(k * k);
  double rss = 0.0;
  long n = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    DragModel d = fit.drag;
    d.final_depth_factor = fit.runs[r].final_depth_factor;
    const auto m = model_response(runs[r], d, sinking::Model::overdamped, d);
    const auto& data = runs[r].trajectory.chi;
    const double w = 1.0 / static_cast<double>(data.size());
    for (std::size_t q = 0; q < data.size(); ++q, ++n) {
      const double res = m.chi[q] - data[q];
      rss += res * res;
      std::vector<double> row(k, 0.0);
      row[0] = m.d_constant[q];
      row[1 + r] = m.d_factor[q];
      for (std::size_t i = 0; i < k; ++i)
        for (std::size_t j = 0; j < k; ++j) {
          a[i * k + j] += w * row[i] * row[j];
          b[i * k + j] += w * w * row[i] * row[j];
        }
    }
  }
  // A^-1 by Gauss-Jordan (A is symmetric positive definite: no pivoting needed at k = 4).
  std::vector<double> inv(k * k, 0.0), m = a;
  for (std::size_t i = 0; i < k; ++i) inv[i * k + i] = 1.0;
  for (std::size_t c = 0; c < k; ++c) {
    const double p = m[c * k + c];
    for (std::size_t j = 0; j < k; ++j) m[c * k + j] /= p, inv[c * k + j] /= p;
    for (std::size_t i = 0; i < k; ++i) {
      if (i == c) continue;
      const double f = m[i * k + c];
      for (std::size_t j = 0; j < k; ++j) m[i * k + j] -= f * m[c * k + j], inv[i * k + j] -= f * inv[c * k + j];
    }
  }
  const double sigma2 = rss / static_cast<double>(n - static_cast<long>(k));
  auto variance = [&](std::size_t j) {  // (sigma2 A^-1 B A^-1)_jj
    double v = 0.0;
    for (std::size_t p = 0; p < k; ++p)
      for (std::size_t q = 0; q < k; ++q) v += inv[j * k + p] * b[p * k + q] * inv[q * k + j];
    return sigma2 * v;
  };
  ASSERT_TRUE(fit.estimate(Parameter::constant)->se);
  const double se_c = std::sqrt(variance(0));
  EXPECT_NEAR(*fit.estimate(Parameter::constant)->se, se_c, 1e-5 * se_c);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    ASSERT_TRUE(fit.runs[r].final_depth_factor_se);
    const double se_f = std::sqrt(variance(1 + r));
    EXPECT_NEAR(*fit.runs[r].final_depth_factor_se, se_f, 1e-5 * se_f) << r;
  }
}

// Levenberg–Marquardt and BOBYQA minimize the same objective: the same C to a small fraction
// of its standard error, the same standard error, in far fewer evaluations for LM.
TEST(Fit, LevenbergMarquardtAndNloptAgree) {
  DragModel truth;
  truth.constant = 0.027;
  truth.pgv_exponent = 1.3;
  for (auto model : {sinking::Model::inertial, sinking::Model::overdamped}) {
    const auto runs = synthetic_runs(truth, model);
    FitOptions o;
    o.model = model;
    o.fit_exponent = true;
    o.leave_one_out = false;
    const auto lm = fit_drag(runs, o);
    o.method = FitMethod::nlopt;
    const auto nl = fit_drag(runs, o);
    ASSERT_TRUE(lm.converged() && nl.converged()) << lm.summary() << nl.summary();
    const double se = *lm.estimate(Parameter::constant)->se;
    EXPECT_LT(std::abs(lm.drag.constant - nl.drag.constant), 0.05 * se) << lm.summary() << nl.summary();
    EXPECT_NEAR(*nl.estimate(Parameter::constant)->se, se, 0.01 * se);
    EXPECT_LE(lm.objective, nl.objective * (1 + 1e-6)) << lm.summary() << nl.summary();
    EXPECT_LT(5 * lm.optimizer.evaluations, nl.optimizer.evaluations) << lm.summary() << nl.summary();
  }
}

// Thin data (issue 13 item 7): two runs a fraction of a half-life long whose chi drops a few
// per cent give a C with a tiny standard error (0.1 % here); the fit must say it is weak, and why. Runs over
// several half-lives at two PGVs are sound.
TEST(Fit, ThinDataMakeAWeakFitWithItsReasons) {
  DragModel truth;
  truth.constant = 1.0;
  std::vector<ReferenceRun> thin;
  // 0.5 s each, t_half = 50 s and 33 s: chi drops a few per cent (the lab sphere starts far
  // above its equilibrium, so it drops faster at first than the linearized t_half says).
  for (double pgv : {0.02, 0.03})
    thin.push_back(synthetic_run(truth, pgv, sinking::Model::overdamped, 9, 0.002, 101, 0.5));
  FitOptions o;
  o.model = sinking::Model::overdamped;
  const auto r = fit_drag(thin, o);
  EXPECT_TRUE(r.weak()) << r.summary();
  EXPECT_STREQ(r.quality(), "weak");
  auto has = [&](const std::string& what) {
    for (const auto& w : r.weak_reasons)
      if (w.rfind(what, 0) == 0) return true;
    return false;
  };
  EXPECT_TRUE(has("runs too short")) << r.summary();
  EXPECT_TRUE(has("chi drop small")) << r.summary();
  EXPECT_NE(r.summary().find("quality      weak"), std::string::npos) << r.summary();
  EXPECT_NE(r.brief().find("weak"), std::string::npos);

  DragModel good;
  good.constant = 0.027;
  const auto sound = fit_drag(synthetic_runs(good, sinking::Model::overdamped, {0.02, 0.03}), o);
  EXPECT_FALSE(sound.weak()) << sound.summary();
  EXPECT_NE(sound.summary().find("quality      sound"), std::string::npos) << sound.summary();
  // An exponent from one PGV is not identifiable: a reason too.
  o.fit_exponent = true;
  o.leave_one_out = false;
  const auto one_pgv = fit_drag(synthetic_runs(good, sinking::Model::overdamped, {0.03, 0.03}), o);
  ASSERT_TRUE(one_pgv.weak()) << one_pgv.summary();
  bool named = false;
  for (const auto& w : one_pgv.weak_reasons)
    named = named || (w.rfind("not identifiable: ", 0) == 0 && w.find("pgv_exponent") != std::string::npos);
  EXPECT_TRUE(named) << one_pgv.summary();
}

// The progress callback sees each stage: the fit, every leave-one-out refit.
TEST(Fit, ProgressReportsEachStage) {
  DragModel truth;
  truth.constant = 0.027;
  const auto runs = synthetic_runs(truth, sinking::Model::overdamped, {0.02, 0.04, 0.08});
  for (const bool profile : {true, false}) {
    FitOptions o;
    o.model = sinking::Model::overdamped;
    o.leave_one_out_profile = profile;
    std::vector<std::string> stages;
    o.progress = [&](const FitProgress& p) {
      if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
      EXPECT_GT(p.evaluations, 0);
      EXPECT_GE(p.best, 0.0);
      // The runs the stage's objective sums over: all three (the fit, the profile of every
      // run), or the two a refit keeps.
      EXPECT_EQ(p.runs, p.stage == "fit" || p.stage == "leave-one-out profile" ? 3 : 2) << p.stage;
      EXPECT_NEAR(p.rms(), std::sqrt(p.best / p.runs), 1e-15);
    };
    fit_drag(runs, o);
    ASSERT_EQ(stages.size(), profile ? 2u : 4u) << profile;
    EXPECT_EQ(stages[0], "fit");
    EXPECT_EQ(stages.back(), profile ? "leave-one-out profile" : "leave-one-out 3/3");
  }
}

namespace {

// Three seeds at each of two PGVs; seed k's runs sink with C = constants[k] (the DEM's chaos
// gives each packing its own time scale), each with its own noise.
std::vector<ReferenceRun> seeded_runs(const std::vector<double>& constants) {
  std::vector<ReferenceRun> runs;
  std::uint64_t noise_seed = 7;
  for (double pgv : {0.03, 0.06})
    for (std::size_t k = 0; k < constants.size(); ++k) {
      DragModel truth;
      truth.constant = constants[k];
      auto run = synthetic_run(truth, pgv, sinking::Model::overdamped, noise_seed++);
      run.trajectory.meta = {
          {"scene", "synthetic.toml"}, {"seed", std::to_string(k + 1)}, {"shaking.amplitude_m", fmt(pgv)}};
      runs.push_back(std::move(run));
    }
  return runs;
}

}  // namespace

// The bootstrap over seeds sees the seed-to-seed spread of C that the Gauss-Newton standard
// error (noise within each run) does not: with seeds at C = 0.024, 0.027 and 0.030 m its
// interval is millimetres wide and lies within them; with seeds that agree, it is as narrow as
// the noise. Single realizations have no bootstrap.
TEST(SeedBootstrap, MeasuresTheSpreadOfCOverSeedsThatTheStandardErrorMisses) {
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.leave_one_out = false;
  SeedBootstrapOptions bo;
  bo.resamples = 60;

  const auto spread = seeded_runs({0.024, 0.027, 0.030});
  ASSERT_EQ(seed_groups(spread).size(), 2u);
  const auto fit = fit_drag(spread, o);
  ASSERT_TRUE(fit.converged()) << fit.summary();
  const double se = *fit.estimate(Parameter::constant)->se;
  const auto b = bootstrap_over_seeds(spread, o, fit, bo);
  EXPECT_EQ(b.points_with_seeds, 2);
  EXPECT_EQ(b.resamples + b.not_converged, 60);
  EXPECT_LE(b.interval.lo, 0.027);
  EXPECT_GE(b.interval.hi, 0.027);
  EXPECT_GE(b.interval.lo, 0.0235);  // a refit lies within the seeds' own constants (and the noise)
  EXPECT_LE(b.interval.hi, 0.0305);
  const double width = b.interval.hi - b.interval.lo;
  EXPECT_GT(width, 10.0 * se) << "the standard error " << se << " knows nothing of the seeds";
  EXPECT_EQ(bootstrap_over_seeds(spread, o, fit, bo).interval.lo, b.interval.lo) << "the RNG seed fixes the interval";

  const auto same = seeded_runs({0.027, 0.027, 0.027});
  const auto b_same = bootstrap_over_seeds(same, o, fit_drag(same, o), bo);
  EXPECT_LT(b_same.interval.hi - b_same.interval.lo, 0.1 * width);
  EXPECT_NEAR(b_same.median, 0.027, 0.001);

  auto single = spread;
  for (auto& r : single) r.trajectory.meta.erase("seed");
  EXPECT_THROW(bootstrap_over_seeds(single, o, fit, bo), ConfigError);
  bo.resamples = 5;
  EXPECT_THROW(bootstrap_over_seeds(spread, o, fit, bo), ConfigError);
  SeedBootstrapOptions loose;
  loose.refit_x_rel_tol = 1e-2;
  ASSERT_EQ(loose.problems().size(), 1u);
  EXPECT_EQ(loose.problems()[0].key, "refit_x_rel_tol");
  EXPECT_THROW(bootstrap_over_seeds(spread, o, fit, loose), ConfigError);
}

// The refits' deviations from the full fit's C are widened by sqrt(n / (n - 1)) for the
// variance resampling n seeds loses (sqrt(3 / 2) with 3 seeds per point), then by Student's
// t_df / z for the few seeds the scatter is known from: 2 points of 3 seeds, df = 4,
// t_4(0.975) / z(0.975) = 2.776445 / 1.959964 = 1.416580 (tabled; scipy.stats gives
// 1.4165796550845). The same refits (the RNG seed fixes them) as the raw interval's, each end
// moved away from C by exactly the product.
TEST(SeedBootstrap, WidensTheRefitsForTheVarianceResamplingLosesAndTheFewSeeds) {
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.leave_one_out = false;
  const auto runs = seeded_runs({0.024, 0.027, 0.030});
  const auto fit = fit_drag(runs, o);
  SeedBootstrapOptions bo;
  bo.resamples = 40;
  const auto wide = bootstrap_over_seeds(runs, o, fit, bo);
  bo.studentize = false;
  const auto variance_only = bootstrap_over_seeds(runs, o, fit, bo);
  bo.widen = false;
  const auto raw = bootstrap_over_seeds(runs, o, fit, bo);
  const double c = fit.drag.constant, w = std::sqrt(1.5), t = 1.4165796550845;
  EXPECT_EQ(wide.degrees_of_freedom, 4);
  EXPECT_DOUBLE_EQ(wide.widening, w);
  EXPECT_NEAR(wide.t_factor, t, 1e-9);
  EXPECT_EQ(variance_only.t_factor, 1.0);
  EXPECT_EQ(raw.widening, 1.0);
  EXPECT_NEAR(variance_only.interval.lo, c + w * (raw.interval.lo - c), 1e-15);
  EXPECT_NEAR(variance_only.interval.hi, c + w * (raw.interval.hi - c), 1e-15);
  EXPECT_NEAR(wide.interval.lo, c + w * t * (raw.interval.lo - c), 1e-15);
  EXPECT_NEAR(wide.interval.hi, c + w * t * (raw.interval.hi - c), 1e-15);
  EXPECT_NE(wide.summary().find("widened x 1.22"), std::string::npos) << wide.summary();
  EXPECT_NE(wide.summary().find("x 1.42 for the scatter's 4 degrees of freedom"), std::string::npos) << wide.summary();
}

// With a factor per run, the refits start from the full fit's factors of the runs they draw:
// the same optimum as a cold start (C to 1e-5 relative on a well-conditioned misfit) in fewer
// ODE solves when both converge to the fit's own 1e-10 (at the default refit tolerance, 1e-7,
// the cold starts stop sooner on these synthetic runs). The seeded runs level off at 0.8 of
// isostasy, far from the cold start's 1. The default tolerance's interval is the same to
// 1e-5 of C.
TEST(SeedBootstrap, WarmRunFactorsReachTheColdStartsOptimum) {
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.leave_one_out = false;
  o.depth_factor_per_run = true;
  o.final_depth_factor = {1.0, 0.3, 1.5};
  auto runs = seeded_runs({0.024, 0.027, 0.030});
  for (auto& r : runs) {
    // Level each run off at 0.8 of its plateau (chi = 1 - 0.8 (1 - chi)), as the DEM's do.
    for (auto& c : r.trajectory.chi) c = 1.0 - 0.8 * (1.0 - c);
  }
  const auto fit = fit_drag(runs, o);
  ASSERT_TRUE(fit.converged()) << fit.summary();
  SeedBootstrapOptions warm;
  warm.resamples = 20;
  const auto by_default = bootstrap_over_seeds(runs, o, fit, warm);
  warm.refit_x_rel_tol = o.least_squares.x_rel_tol;
  auto cold = warm;
  cold.warm_run_factors = false;
  // The same resamples (the RNG seed), refitted both ways; the per-refit constants compared
  // through the medians and ends of the two intervals.
  const auto bw = bootstrap_over_seeds(runs, o, fit, warm);
  const auto bc = bootstrap_over_seeds(runs, o, fit, cold);
  ASSERT_EQ(bw.resamples, 20);
  ASSERT_EQ(bc.resamples, 20);
  EXPECT_NEAR(bw.median, bc.median, 1e-5 * bc.median);
  EXPECT_NEAR(bw.interval.lo, bc.interval.lo, 1e-5 * bc.median);
  EXPECT_NEAR(bw.interval.hi, bc.interval.hi, 1e-5 * bc.median);
  EXPECT_LT(bw.solves, bc.solves) << "a warm start costs fewer solves";
  EXPECT_NEAR(by_default.interval.lo, bw.interval.lo, 1e-5 * bw.median);
  EXPECT_NEAR(by_default.interval.hi, bw.interval.hi, 1e-5 * bw.median);
  EXPECT_LT(by_default.solves, bw.solves) << "the coarser tolerance costs fewer solves";
}
