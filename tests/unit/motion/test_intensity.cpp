// Intensity measures against closed forms. The sine x = A sin(w t) over n whole periods
// (D = n T) has PGA = A w^2, PGV = A w, PGD = A, Arias I_A = pi/(2g) (A w^2)^2 D/2 and
// CAV = int |a| = (2/pi) A w^2 D. Sampling: f = 2 Hz at dt = 1e-4 s (5000 samples per period,
// w dt = 1.26e-3) puts a sample on every peak and zero (T/4 = 1250 dt), makes the trapezoid
// rule exact for a^2 (a trigonometric polynomial over whole periods) and leaves the
// integration's error at (w dt)^2 / 12 = 1.3e-7 in v and d: 1e-6 relative holds with margin.
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"
#include "liquefy/motion/intensity.hpp"

namespace {

using namespace liquefy;
using namespace liquefy::motion;

constexpr double A = 0.004, f = 2.0, D = 5.0, dt = 1e-4;
const double w = 2.0 * pi * f;

void expect_rel(double got, double want, double tol, const char* what) {
  EXPECT_NEAR(got, want, tol * std::abs(want)) << what << ": got " << got << ", want " << want;
}

}  // namespace

TEST(MotionSine, GivesTheAnalyticPgaPgvPgdAriasAndCav) {
  const auto m = sine_motion(A, f, D, dt);
  ASSERT_EQ(m.size(), 50001u);
  const auto im = intensity_measures(m);
  expect_rel(im.pga, A * w * w, 1e-6, "PGA");
  expect_rel(im.pga_g, A * w * w / standard_gravity, 1e-6, "PGA in g");
  expect_rel(im.pgv, A * w, 1e-6, "PGV");
  expect_rel(im.pgd, A, 1e-6, "PGD");
  expect_rel(im.arias, pi / (2.0 * standard_gravity) * std::pow(A * w * w, 2) * D / 2.0, 1e-6, "Arias");
  expect_rel(im.cav, 2.0 / pi * A * w * w * D, 1e-6, "CAV");
  // Whole periods: no offset to remove, and the corrected motion starts at v = A w, like x = A sin(wt).
  EXPECT_NEAR(im.acceleration_offset, 0.0, 1e-9 * A * w * w);
  expect_rel(im.initial_velocity, A * w, 1e-6, "v(0)");
  EXPECT_NEAR(im.t_pga, 0.125, 1e-12);  // the first peak, T/4
}

TEST(MotionSine, PhysicsShakingGivesTheSameRecord) {
  physics::Shaking s;
  s.amplitude = A;
  s.frequency = f;
  const auto a = sine_motion(s, 1.0, 0.01), b = sine_motion(A, f, 1.0, 0.01);
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.size(), 101u);
  // x = A sin(w t): a = -A w^2 sin(w t), negative just after t = 0.
  EXPECT_LT(a.a[1], 0.0);
}

TEST(MotionSine, MeanPeriodAndPredominantFrequencyAreThoseOfTheSine) {
  const auto m = sine_motion(A, f, 20.0, 0.005);
  const auto s = fourier_amplitudes(m);
  EXPECT_LE(s.df, 0.05);
  EXPECT_NEAR(predominant_frequency(s), f, s.df);
  // Leakage spreads a finite sine's energy both ways; T_m stays within 2 % of 1/f.
  EXPECT_NEAR(mean_period(s), 1.0 / f, 0.02 / f);
}

TEST(MotionBaseline, RemovesAConstantOffsetAndKeepsTheSinesVelocity) {
  auto m = sine_motion(A, f, D, dt);
  const double offset = 0.02;  // m/s^2, 1/8 of the PGA
  for (double& x : m.a) x += offset;
  const auto c = baseline_correct(m);
  EXPECT_NEAR(c.acceleration_offset, offset, 1e-6 * offset);
  const auto im = intensity_measures(m, c);
  expect_rel(im.pgv, A * w, 1e-6, "PGV after the correction");
  expect_rel(im.pgd, A, 1e-6, "PGD after the correction");
  // Uncorrected, the velocity from rest ends at offset D = 0.1 m/s, twice the PGV.
  const auto raw = integrate(m.a, m.dt);
  EXPECT_NEAR(raw.v.back(), offset * D, 1e-6 * offset * D);
}

TEST(MotionBaseline, IntegrationIsExactForALinearAcceleration) {
  // a = 1 + 2t: v = t + t^2, d = t^2/2 + t^3/3 from rest.
  const double h = 0.1;
  std::vector<double> a(11);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = 1.0 + 2.0 * h * static_cast<double>(i);
  const auto r = integrate(a, h);
  EXPECT_NEAR(r.v.back(), 2.0, 1e-13);
  EXPECT_NEAR(r.d.back(), 0.5 + 1.0 / 3.0, 1e-13);
}

TEST(MotionDuration, D5_95OfAnExponentialEnvelopeIsAnalytic) {
  // a = exp(-t / tau): I_A(t) / I_A(D) = (1 - exp(-2t/tau)) / (1 - exp(-2D/tau)), so
  // t_p = -tau/2 ln(1 - p (1 - exp(-2D/tau))).
  const double tau = 1.0, len = 4.0, h = 1e-4;
  GroundMotion m;
  m.dt = h;
  for (int i = 0; i <= 40000; ++i) m.a.push_back(std::exp(-i * h / tau));
  const auto t_at = [&](double p) { return -tau / 2.0 * std::log(1.0 - p * (1.0 - std::exp(-2.0 * len / tau))); };
  const auto d = significant_duration(m);
  expect_rel(d.t_start, t_at(0.05), 1e-6, "t5");
  expect_rel(d.t_end, t_at(0.95), 1e-6, "t95");
  expect_rel(d.duration, t_at(0.95) - t_at(0.05), 1e-6, "D5-95");
}

TEST(MotionDuration, D5_95OfABoxedSineIsNinetyPercentOfTheBox) {
  // Quiet for 1 s, a 10 Hz sine from 1 to 3 s, quiet to 5 s: I_A grows as (t - 1)/2 minus a
  // ripple sin(2w t)/(4w), so t5 and t95 sit within 1/(2w) = 8 ms of 1.1 and 2.9 s.
  const double h = 1e-3;
  GroundMotion m;
  m.dt = h;
  for (int i = 0; i <= 5000; ++i) {
    const double t = i * h;
    m.a.push_back(t >= 1.0 && t <= 3.0 ? std::sin(2.0 * pi * 10.0 * t) : 0.0);
  }
  const auto d = significant_duration(m);
  EXPECT_NEAR(d.t_start, 1.1, 0.008);
  EXPECT_NEAR(d.t_end, 2.9, 0.008);
  EXPECT_NEAR(d.duration, 1.8, 0.016);
}

TEST(MotionExceedance, TimeAboveAndCountOfASineMatchTheClosedForm) {
  // |sin(wt)| > s on (asin s, pi - asin s) of every half period: (pi - 2 asin s) / w each, 2n of them.
  const auto m = sine_motion(A, f, D, dt);
  const double pga = A * w * w, s = 0.6;
  const auto e = exceedance(m, s * pga);
  expect_rel(e.time_above, 2.0 * f * D * (pi - 2.0 * std::asin(s)) / w, 1e-6, "time above");
  EXPECT_EQ(e.exceedances, 20);
  EXPECT_DOUBLE_EQ(e.cycles, 10.0);
  const auto none = exceedance(m, 1.01 * pga);
  EXPECT_EQ(none.exceedances, 0);
  EXPECT_EQ(none.time_above, 0.0);
}

TEST(MotionWindow, KeepsTheRecordsOwnTimesAndScalingReachesTheTarget) {
  const auto m = sine_motion(A, f, D, 0.01);
  const auto cut = window(m, 1.0, 2.0);
  EXPECT_NEAR(cut.t0, 1.0, 1e-12);
  EXPECT_EQ(cut.size(), 101u);
  EXPECT_EQ(cut.a.front(), m.a[100]);
  const auto s = scaled_to_pga(m, 0.3);
  EXPECT_NEAR(intensity_measures(s).pga_g, 0.3, 1e-12);
  EXPECT_NEAR(scaled(m, 2.0).a[7], 2.0 * m.a[7], 1e-15);
  EXPECT_THROW(window(m, 2.0, 1.0), ConfigError);
  EXPECT_THROW(window(m, 10.0, 11.0), ConfigError);
  EXPECT_THROW(scaled(m, -1.0), ConfigError);
  GroundMotion zero;
  zero.dt = 0.01;
  zero.a.assign(10, 0.0);
  EXPECT_THROW(scaled_to_pga(zero, 0.3), ConfigError);
  EXPECT_THROW(significant_duration(zero), ConfigError);
  EXPECT_EQ(intensity_measures(zero).d5_95.duration, 0.0);
}

TEST(MotionValidate, RefusesBadSamplingAndNonFiniteSamples) {
  GroundMotion m;
  m.dt = 0.0;
  m.a = {1.0, 2.0};
  EXPECT_THROW(validate(m), ConfigError);
  m.dt = 0.01;
  m.a = {1.0};
  EXPECT_THROW(validate(m), ConfigError);
  m.a = {1.0, std::nan("")};
  EXPECT_THROW(validate(m), ConfigError);
}
