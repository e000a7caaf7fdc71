// The automated half-life procedure, the law comparison and the run analysis on synthetic
// trajectories whose answers are known: an exponential with noise and an h_inf off the
// isostatic depth, a logarithmic creep, runs too short, and the three regimes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "liquefy/analysis/half_life.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"

using namespace liquefy::analysis;
using liquefy::physics::Regime;

namespace {

// The paper's DEM scale: a 12 mm disc half immersed (h0 = r), isostatic ~0.0215 m.
constexpr double h0 = 0.012, h_iso = 0.0215;
constexpr double rate = 1000.0;  // Hz, one row per ms like `liquefy dem`

struct Synthetic {
  std::vector<double> t, h, chi, ay;
};

// h from `law`, Gaussian noise of s.d. noise_h (m) on h, chi linear in h (1 at h0, 0 at h_iso),
// ay Gaussian of s.d. ay_sd (m/s^2). Fixed seeds: the same samples on every run.
template <class F>
Synthetic make(double duration, F law, double noise_h, double ay_sd, unsigned seed = 7) {
  Synthetic s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n_h(0.0, noise_h), n_a(0.0, ay_sd);
  for (int i = 0; i <= static_cast<int>(duration * rate); ++i) {
    const double t = i / rate;
    s.t.push_back(t);
    s.h.push_back(law(t) + (noise_h > 0 ? n_h(rng) : 0.0));
    s.chi.push_back(1.0 - (s.h.back() - h0) / (h_iso - h0));
    s.ay.push_back(ay_sd > 0 ? n_a(rng) : 0.0);
  }
  return s;
}

Trajectory trajectory_of(const Synthetic& s, bool with_h_iso = true) {
  Trajectory t;
  t.source = "synthetic.csv";
  auto& h = t.header;  // typed, as io's reader gives it
  h.source = t.source;
  h.gamma = 0.2, h.frequency = 12.0, h.pgv = 0.0265, h.saturated = true, h.h0 = 0.012, h.accel_window = 0.01;
  if (with_h_iso) h.h_iso = 0.0215, h.h_iso_given = true;
  t.t = s.t, t.h = s.h, t.chi = s.chi, t.ay = s.ay;
  return t;
}

// The paper's grid point k of 15 over +-15 % of h_iso.
double grid_point(int k) { return h_iso * (0.85 + 0.30 * k / 14.0); }

}  // namespace

TEST(HalfLife, RecoversTheHalfLifeAndTheOffsetHInfFromANoisyExponential) {
  // True h_inf 6.4 % above h_iso, on the paper's grid (k = 10), so what remains is the
  // noise's error, not the grid's. t_half = 1.7 s (the paper's T0), 10 s at 1 kHz.
  const double h_inf = grid_point(10), t_half = 1.7, lambda = std::log(2.0) / t_half;
  const double noise = 5e-5;  // m: 0.5 % of h_inf - h0 = 0.0104 m
  const auto s = make(
      10.0, [&](double t) { return h_inf - (h_inf - h0) * std::exp(-lambda * t); }, noise, 0.0);
  const auto r = fit_half_life(s.t, s.h, h0, h_iso);
  ASSERT_TRUE(r.ok()) << r.summary();
  EXPECT_DOUBLE_EQ(r.h_inf, h_inf) << r.summary();
  // Tolerance: ln H carries noise sigma / ((h_inf - h0) H), 0.005 at t = 0 and 0.1 at
  // t = 7.5 s; the OLS slope over the ~8-10 s window then has a s.d. of about 0.3 % of
  // lambda (10^4 points), and ln(H + noise) is biased low by sigma^2 / (2 H^2) in the tail,
  // which steepens the slope by ~1 % (measured: -0.4 .. -0.7 % for seeds 1-6). 3 % is both
  // with a margin; a neighbouring h_inf of the grid (2.1 % of h_iso away) moves t_half by
  // 7 % or more.
  EXPECT_NEAR(r.t_half, t_half, 0.03 * t_half) << r.summary();
  EXPECT_GE(r.window_end - r.window_start, 3.0);
  EXPECT_LT(r.r, -0.99);
  EXPECT_GT(r.points, 3000);
}

TEST(HalfLife, OffGridHInfCostsAtMostTheGridsResolution) {
  // h_inf 5 % above h_iso falls between grid points 10 and 9 (4.29 % and 6.43 %): the nearer
  // one is off by 0.7 % of h_iso = 2 % of h_inf - h0, which bends ln H where H ~ 0.02..0.1 and
  // biases lambda by ~5-8 % over a window reaching H ~ 0.05 (measured: -6.9 % for seeds 1-6).
  // 10 % bounds it; a window that ran into the levelled-off tail gave +27 % before the
  // halves criterion, so this test fails if that criterion is lost.
  const double h_inf = 1.05 * h_iso, t_half = 1.7, lambda = std::log(2.0) / t_half;
  const auto s = make(
      10.0, [&](double t) { return h_inf - (h_inf - h0) * std::exp(-lambda * t); }, 5e-5, 0.0);
  const auto r = fit_half_life(s.t, s.h, h0, h_iso);
  ASSERT_TRUE(r.ok()) << r.summary();
  EXPECT_NEAR(r.t_half, t_half, 0.10 * t_half) << r.summary();
  EXPECT_NEAR(r.h_inf, h_inf, 0.022 * h_iso) << r.summary();  // one grid step
}

TEST(HalfLife, NoiseFreeExponentialAtHIsoIsExact) {
  const double lambda = std::log(2.0) / 0.9;
  const auto s = make(
      8.0, [&](double t) { return h_iso - (h_iso - h0) * std::exp(-lambda * t); }, 0.0, 0.0);
  const auto r = fit_half_life(s.t, s.h, h0, h_iso);
  ASSERT_TRUE(r.ok()) << r.summary();
  EXPECT_DOUBLE_EQ(r.h_inf, grid_point(7));  // the grid's centre is h_iso itself
  EXPECT_NEAR(r.t_half, 0.9, 1e-6);          // only rounding: ln H is exactly straight
}

TEST(HalfLife, RunShorterThanTheWindowIsTooShortNotACrash) {
  const auto s = make(
      2.0, [](double t) { return h0 + 0.004 * t; }, 0.0, 0.0);
  const auto r = fit_half_life(s.t, s.h, h0, h_iso);
  EXPECT_EQ(r.status, HalfLifeStatus::too_short);
  EXPECT_NE(r.summary().find("shorter than the 3 s window"), std::string::npos) << r.summary();
  EXPECT_EQ(fit_half_life(std::vector<double>{}, std::vector<double>{}, h0, h_iso).status, HalfLifeStatus::too_short);
  EXPECT_EQ(fit_half_life(std::vector<double>{0.0}, std::vector<double>{h0}, h0, h_iso).status,
            HalfLifeStatus::too_short);
}

// Bad options are the caller's error: every one is a ConfigError keyed half_life.<field>, not
// the run's status (they once came back as not_straight, as if the run were to blame).
TEST(HalfLife, BadOptionsAreAConfigErrorNamingEachFieldNotARunStatus) {
  const auto s = make(
      5.0, [](double t) { return h_iso - (h_iso - h0) * std::exp(-t); }, 0.0, 0.0);
  HalfLifeOptions o;
  o.min_window = -1;
  o.h_inf_count = 0;
  o.max_slope_change = NAN;
  EXPECT_EQ(o.problems().size(), 3u);
  try {
    (void)fit_half_life(s.t, s.h, h0, h_iso, o);
    FAIL() << "bad options must throw";
  } catch (const liquefy::ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 3u);
    EXPECT_EQ(e.problems()[0].key, "half_life.min_window");
    EXPECT_EQ(e.problems()[1].key, "half_life.h_inf_count");
    EXPECT_EQ(e.problems()[2].key, "half_life.max_slope_change");
    EXPECT_EQ(e.problems()[0].str(), "half_life.min_window = -1 violates min_window > 0 s");
  }
  EXPECT_TRUE(HalfLifeOptions{}.problems().empty());
}

TEST(HalfLife, StillIntruderIsNotSinking) {
  const auto s = make(
      5.0, [](double) { return h0; }, 1e-5, 0.0);
  const auto r = fit_half_life(s.t, s.h, h0, h_iso);
  EXPECT_EQ(r.status, HalfLifeStatus::not_sinking) << r.summary();
  EXPECT_EQ(fit_half_life(s.t, s.h, h0, h0 * 0.9).status, HalfLifeStatus::not_sinking);  // h_iso above h0
}

TEST(Laws, LogarithmicCreepFitsTheLogarithmBetterAndIsSlowLiquefaction) {
  // h = h0 + b ln(1 + t / 0.5 s), 30 % of the way to h_iso after 10 s; noise as above.
  const double b = 0.3 * (h_iso - h0) / std::log(21.0);
  const auto s = make(
      10.0, [&](double t) { return h0 + b * std::log1p(t / 0.5); }, 5e-5, 0.2);
  const auto c = compare_laws(s.t, s.h);
  ASSERT_TRUE(c.fitted);
  EXPECT_EQ(c.better, Law::logarithmic) << c.summary();
  EXPECT_LT(c.rss_log, 0.8 * c.rss_exp) << c.summary();  // clearly, not by a hair
  const auto a = analyze_trajectory(trajectory_of(s));
  EXPECT_EQ(a.cls.regime, Regime::hl);
  EXPECT_EQ(a.law, SinkingLaw::slow) << a.summary();
}

TEST(Laws, ExponentialSinkingFitsTheExponentialBetter) {
  const double lambda = std::log(2.0) / 1.7;
  const auto s = make(
      10.0, [&](double t) { return h_iso - (h_iso - h0) * std::exp(-lambda * t); }, 5e-5, 0.2);
  const auto c = compare_laws(s.t, s.h);
  ASSERT_TRUE(c.fitted);
  EXPECT_EQ(c.better, Law::exponential) << c.summary();
  EXPECT_NEAR(c.lambda, lambda, 0.03 * lambda) << c.summary();  // the grid step is 4.7 %: +-2.4 %
  EXPECT_GT(c.r2_exp, 0.999);
}

TEST(RunAnalysis, ClassifiesSyntheticRigidHlAndGelRuns) {
  const double lambda = std::log(2.0) / 1.7;
  const auto sinking = [&](double t) { return h_iso - (h_iso - h0) * std::exp(-lambda * t); };
  // Rigid: chi drops 2 % (< 5 %); H.L.: sinks, ay s.d. 0.2 m/s^2 (< 0.6); G.E.L.: ay s.d. 1.5.
  const auto rigid = analyze_trajectory(trajectory_of(make(
      5.0, [](double t) { return h0 + 0.0002 * t / 5.0; }, 0.0, 0.2)));
  EXPECT_EQ(rigid.cls.regime, Regime::rigid);
  EXPECT_EQ(rigid.half_life.status, HalfLifeStatus::not_sinking);
  EXPECT_FALSE(rigid.t_half_pgv);
  const auto hl = analyze_trajectory(trajectory_of(make(10.0, sinking, 5e-5, 0.2)));
  EXPECT_EQ(hl.cls.regime, Regime::hl);
  EXPECT_EQ(hl.law, SinkingLaw::exp);
  ASSERT_TRUE(hl.t_half_pgv) << hl.summary();
  EXPECT_NEAR(*hl.t_half_pgv, 1.7 * 0.0265, 0.03 * 1.7 * 0.0265);  // the 3 % of the half-life test
  const auto gel = analyze_trajectory(trajectory_of(make(10.0, sinking, 5e-5, 1.5)));
  EXPECT_EQ(gel.cls.regime, Regime::gel);
  EXPECT_NEAR(gel.cls.accel_sd, 1.5, 0.05);  // 10^4 samples: s.d. of the s.d. ~0.7 %
}

// Without the law comparison (AnalysisOptions::laws = false, the fit's cross-check) the
// analysis is the same but for the laws, left unfitted.
TEST(RunAnalysis, WithoutTheLawsTheHalfLifeIsTheSame) {
  const double lambda = std::log(2.0) / 1.7;
  const auto run = trajectory_of(make(
      10.0, [&](double t) { return h_iso - (h_iso - h0) * std::exp(-lambda * t); }, 5e-5, 0.2));
  AnalysisOptions o;
  const auto full = analyze_trajectory(run, o);
  o.laws = false;
  const auto lean = analyze_trajectory(run, o);
  ASSERT_TRUE(full.half_life.ok() && lean.half_life.ok());
  EXPECT_EQ(lean.half_life.t_half, full.half_life.t_half);
  EXPECT_EQ(lean.cls.regime, full.cls.regime);
  EXPECT_EQ(full.law, SinkingLaw::exp);
  EXPECT_EQ(lean.law, SinkingLaw::none);
  EXPECT_FALSE(lean.laws.fitted);
}

TEST(RunAnalysis, ExperimentThresholdIsTenPercent) {
  // chi drops 7 %: liquefied for a simulation (5 %), rigid for an experiment (10 %).
  const auto s = make(
      5.0, [](double t) { return h0 + 0.07 * (h_iso - h0) * t / 5.0; }, 0.0, 0.1);
  EXPECT_EQ(analyze_trajectory(trajectory_of(s)).cls.regime, Regime::hl);
  AnalysisOptions exp;
  exp.criteria = regime_criteria(DataKind::experiment);
  EXPECT_EQ(analyze_trajectory(trajectory_of(s), exp).cls.regime, Regime::rigid);
}

TEST(RunAnalysis, MissingMetadataNamesTheFileAndEveryKey) {
  auto t = trajectory_of(make(
      1.0, [](double) { return h0; }, 0.0, 0.1));
  t.header.pgv.reset();
  t.header.gamma.reset();
  try {
    analyze_trajectory(t);
    FAIL() << "no error";
  } catch (const liquefy::ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 2u) << e.what();
    EXPECT_EQ(e.problems()[0].key, "shaking.gamma");
    EXPECT_EQ(e.problems()[1].key, "shaking.pgv_m_s");
    EXPECT_NE(std::string(e.what()).find("synthetic.csv"), std::string::npos);
  }
  // A sinking run needs h_iso; a rigid one does not.
  const double lambda = std::log(2.0) / 1.7;
  const auto sinks =
      trajectory_of(make(
                        5.0, [&](double x) { return h_iso - (h_iso - h0) * std::exp(-lambda * x); }, 0.0, 0.1),
                    false);
  EXPECT_THROW(analyze_trajectory(sinks), liquefy::ConfigError);
  EXPECT_NO_THROW(analyze_trajectory(trajectory_of(make(
                                                       5.0, [](double) { return h0; }, 0.0, 0.1),
                                                   false)));
}

TEST(Spread, MedianQuartilesAndExtremes) {
  const auto s = spread_of({4.0, 1.0, 3.0, 2.0, NAN});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.q1, 1.75);
  EXPECT_EQ(spread_of({}).count, 0);
  const auto x = scaled_time(std::vector<double>{0.0, 2.0}, 0.01);
  EXPECT_DOUBLE_EQ(x[1], 0.02);
}

TEST(RunAnalysis, AnIntruderStoppingShortOfIsostasyNeedsTheGridAroundItsFinalDepth) {
  // The bundled DEM's runs level off near 0.7 h_iso: the paper's grid (h_iso +- 15 %) misses
  // that plateau, so ln H bends and no window is straight, or the slope is far off. Centred
  // on the final depth (6 s = 5 half-lives: 3 % short of the plateau, inside the grid's
  // step) the half-life comes back within the off-grid bound of the test above (10 %).
  const double h_inf = 0.7 * h_iso, t_half = 1.2, lambda = std::log(2.0) / t_half;
  const auto s = make(
      6.0, [&](double t) { return h_inf - (h_inf - h0) * std::exp(-lambda * t); }, 2e-5, 0.0);
  const Trajectory t = trajectory_of(s);
  const auto paper = analyze_trajectory(t);
  EXPECT_FALSE(paper.half_life.ok() && std::abs(paper.half_life.t_half - t_half) < 0.1 * t_half)
      << paper.half_life.summary();
  AnalysisOptions o;
  o.h_inf_from_final = true;
  const auto centred = analyze_trajectory(t, o);
  ASSERT_TRUE(centred.half_life.ok()) << centred.half_life.summary();
  EXPECT_NEAR(centred.half_life.t_half, t_half, 0.10 * t_half) << centred.half_life.summary();
}
