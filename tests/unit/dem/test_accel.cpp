// dem::AccelSampler, the in-run G.E.L. statistic, on signals with a known answer: a sine
// velocity, whose acceleration differenced over a window W is again a sine of amplitude
// 2 V sin(w W / 2) / W; a ramp (constant acceleration, s.d. 0); the start-up rule (nothing
// until one window of samples lies behind); and save/load continuing bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "liquefy/dem/accel.hpp"

using namespace liquefy::dem;

namespace {

constexpr double dt = 1e-4;  // s, the run's sample interval

double sine_v(double t) { return 0.02 * std::sin(2 * std::numbers::pi * 10.0 * t); }  // 10 Hz, 0.02 m/s

}  // namespace

TEST(AccelSampler, SineVelocityGivesTheAnalyticSdOfItsDifferencedAcceleration) {
  const std::vector<double> windows{0.005, 0.010, 0.015, 0.020};
  AccelSampler s(dt, windows);
  // Each window on its own sampler: one window of lead-in, then 10 whole periods of 10 Hz
  // (10000 accelerations), so the accelerations cover whole periods exactly.
  double previous = 0.0;
  for (std::size_t k = 0; k < windows.size(); ++k) {
    AccelSampler one(dt, {windows[k]});
    const long lag = std::lround(windows[k] / dt), n = 10000;
    for (long i = 0; i < lag + n; ++i) one.add(sine_v(static_cast<double>(i) * dt));
    ASSERT_EQ(one.stats(0).n, n);
    const double w = 2 * std::numbers::pi * 10.0, W = one.window(0);
    const double amplitude = 2 * 0.02 * std::sin(w * W / 2) / W;
    // Over whole periods: mean 0, population variance amplitude^2 / 2; sd() is the sample s.d.
    const double expected = amplitude / std::sqrt(2.0) * std::sqrt(static_cast<double>(n) / (n - 1));
    EXPECT_NEAR(one.stats(0).mean, 0.0, 1e-12);
    EXPECT_NEAR(one.sd(0), expected, 1e-10 * expected) << "window " << W;
    // The longer the window, the more the shaking-frequency signal is averaged away.
    if (k > 0) {
      EXPECT_LT(one.sd(0), previous);
    }
    previous = one.sd(0);
  }
  // All four windows in one pass: each from its own first whole window.
  for (long i = 0; i < 1000; ++i) s.add(sine_v(static_cast<double>(i) * dt));
  for (std::size_t k = 0; k < windows.size(); ++k) {
    EXPECT_DOUBLE_EQ(s.window(k), windows[k]);
    EXPECT_EQ(s.stats(k).n, 1000 - std::lround(windows[k] / dt));
  }
}

TEST(AccelSampler, NothingBeforeOneWindowAndRampIsConstant) {
  AccelSampler s(dt, {0.01});
  for (long i = 0; i <= 100; ++i) {
    EXPECT_EQ(s.stats(0).n, 0);
    s.add(0.5 + 3.0 * static_cast<double>(i) * dt);  // a = 3 m/s^2
  }
  EXPECT_EQ(s.stats(0).n, 1);  // the 101st sample is one window after the first
  for (long i = 101; i < 500; ++i) s.add(0.5 + 3.0 * static_cast<double>(i) * dt);
  EXPECT_NEAR(s.stats(0).mean, 3.0, 1e-9);
  EXPECT_NEAR(s.sd(0), 0.0, 1e-9);
}

TEST(AccelSampler, WelfordMatchesTwoPassAndSaveLoadContinuesBitForBit) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-3);
  std::vector<double> v(3000);
  for (auto& x : v) x = noise(rng);
  AccelSampler whole(dt, {0.005, 0.02});
  for (double x : v) whole.add(x);
  // Two-pass reference for the 5 ms window.
  std::vector<double> a;
  for (std::size_t i = 50; i < v.size(); ++i) a.push_back((v[i] - v[i - 50]) / 0.005);
  double mean = 0, ss = 0;
  for (double x : a) mean += x / static_cast<double>(a.size());
  for (double x : a) ss += (x - mean) * (x - mean);
  EXPECT_NEAR(whole.sd(0), std::sqrt(ss / static_cast<double>(a.size() - 1)), 1e-12 * whole.sd(0));

  AccelSampler first(dt, {0.005, 0.02});
  for (std::size_t i = 0; i < 1234; ++i) first.add(v[i]);
  std::stringstream buf;
  first.save(buf);
  AccelSampler resumed;
  resumed.load(buf);
  for (std::size_t i = 1234; i < v.size(); ++i) resumed.add(v[i]);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(resumed.sd(k), whole.sd(k));  // bitwise
    EXPECT_EQ(resumed.stats(k).n, whole.stats(k).n);
  }
  std::stringstream cut(buf.str().substr(0, 20));
  EXPECT_THROW(resumed.load(cut), std::runtime_error);
}
