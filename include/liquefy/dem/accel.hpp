// The intruder's vertical-acceleration statistic (the paper's G.E.L. criterion), computed
// inside the run from the vertical velocity sampled at a fixed interval: the velocity is
// differenced over a window of whole samples and the running mean and variance of those
// accelerations kept (Welford), for several windows in the same pass. It depends on the
// sample interval and the windows only, never on how often the trajectory is written.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <vector>

namespace liquefy::dem {

// The paper records the run every 100 steps of dt = 1e-6 s: the velocity is sampled at that
// rate, whatever the scene's time step (rounded to whole steps, at least one).
inline constexpr double accel_sample_interval = 1e-4;  // s

// Why the default dem.accel_window (bed.hpp) is 10 ms. The G.E.L. criterion is the s.d. of
// the intruder's vertical acceleration, > 0.6 m/s^2. The paper records every 100 steps
// (1e-4 s) but does not say how it turned that record into an acceleration, so the window is
// our choice, not the paper's. It cannot be the per-sample difference: 1e-4 s is only a few
// contact times (grain-grain pi sqrt(m / 2k) ~ 3e-5 s, the intruder's sqrt(m_B / k) ~ 7e-5 s),
// and single contacts throw that acceleration far above 0.6 m/s^2 even when the intruder
// sinks smoothly (DESIGN.md, trap 1). The criterion is meant to see the intruder jolted at
// the shaking's time scale, so the window must (1) average over many samples and contacts
// (10 ms = 100 samples, ~150 intruder contact times) and (2) stay short against the shaking
// period: a window W passes a signal of frequency f with gain sin(pi f W) / (pi f W). 10 ms
// is 1/8 of the period at 12 Hz (gain 0.98; 0.95 at 18 Hz, 0.91 at 24 Hz, the highest
// frequency run here), while 20 ms cuts 24 Hz to 0.66: 10 ms is the longest window that
// passes 7-24 Hz to within 10 %. The s.d. still falls with the window faster than that gain
// (0.90, 0.73, 0.54, 0.35 m/s^2 at 5, 10, 15, 20 ms on one run: the jolts are shorter than
// the period), so the criterion is sensitive to this choice and every run reports the four.
// The windows whose s.d. every run also reports, to show how much the criterion hinges on
// the window (the headline uses dem.accel_window, 10 ms by default; see bed.hpp).
inline constexpr double accel_sensitivity_windows[] = {0.005, 0.010, 0.015, 0.020};  // s

// Welford's running mean and variance; sd() is the sample s.d. (n - 1), as gsl_stats_sd.
struct RunningStats {
  std::int64_t n = 0;
  double mean = 0.0, m2 = 0.0;
  void add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  [[nodiscard]] double variance() const { return n > 1 ? m2 / static_cast<double>(n - 1) : 0.0; }
  [[nodiscard]] double sd() const;
};

class AccelSampler {
 public:
  AccelSampler() = default;
  // `interval` in s between samples; each window (s) is rounded to whole samples (at least 1).
  AccelSampler(double interval, const std::vector<double>& windows);

  // The velocity at the next sample time, the first at the start of shaking. Window k gets
  // its first acceleration once a whole window of samples lies behind: one window after
  // the start, so no difference straddles it.
  void add(double v);

  [[nodiscard]] std::size_t windows() const { return lags_.size(); }
  [[nodiscard]] double window(std::size_t k) const {
    return static_cast<double>(lags_[k]) * interval_;
  }  // s, as rounded
  [[nodiscard]] const RunningStats& stats(std::size_t k) const { return stats_[k]; }
  [[nodiscard]] double sd(std::size_t k) const { return stats_[k].sd(); }
  [[nodiscard]] double interval() const { return interval_; }
  [[nodiscard]] std::int64_t samples() const { return count_; }

  // The whole state, so a resumed run continues bit for bit.
  void save(std::ostream& out) const;
  void load(std::istream& in);  // throws std::runtime_error when truncated or corrupt

 private:
  double interval_ = accel_sample_interval;
  std::vector<std::int64_t> lags_;  // samples per window
  std::vector<RunningStats> stats_;
  std::vector<double> ring_;  // the last max(lags) + 1 velocities
  std::int64_t count_ = 0;    // samples so far
};

}  // namespace liquefy::dem
