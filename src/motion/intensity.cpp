// Intensity measures (intensity.hpp): Arias, D5-95, CAV, Fourier amplitudes and the mean
// period, peaks, exceedance of a level. A small radix-2 FFT lives here so that the module
// stays free of C libraries (GSL is behind core and physics' own files).
#include "liquefy/motion/intensity.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::motion {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// In-place iterative radix-2 Cooley-Tukey; x.size() a power of two.
void fft(std::vector<std::complex<double>>& x) {
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * pi / static_cast<double>(len);
    for (std::size_t i = 0; i < n; i += len)
      for (std::size_t k = 0; k < len / 2; ++k) {
        // The twiddle computed directly (not by repeated products) keeps the error at rounding.
        const std::complex<double> w = std::polar(1.0, angle * static_cast<double>(k));
        const auto u = x[i + k], v = x[i + k + len / 2] * w;
        x[i + k] = u + v;
        x[i + k + len / 2] = u - v;
      }
  }
}

// The index and value of max |y|, the first where several tie.
std::pair<std::size_t, double> peak(const std::vector<double>& y) {
  std::size_t at = 0;
  double best = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (std::abs(y[i]) > best) best = std::abs(y[i]), at = i;
  return {at, best};
}

}  // namespace

std::vector<double> arias_cumulative(const GroundMotion& m) {
  validate(m);
  std::vector<double> out(m.size(), 0.0);
  const double k = pi / (2.0 * standard_gravity) * m.dt * 0.5;
  for (std::size_t i = 0; i + 1 < m.size(); ++i) out[i + 1] = out[i] + k * (m.a[i] * m.a[i] + m.a[i + 1] * m.a[i + 1]);
  return out;
}

SignificantDuration significant_duration(const GroundMotion& m, double lo, double hi) {
  if (!(lo >= 0.0 && lo < hi && hi <= 1.0))
    throw ConfigError("", "significant_duration",
                      "fractions " + fmt(lo) + ", " + fmt(hi) + " violate 0 <= lo < hi <= 1");
  const auto ia = arias_cumulative(m);
  const double total = ia.back();
  if (!(total > 0.0))
    throw ConfigError("", "significant_duration", "is undefined for a record whose every sample is 0");
  const auto time_at = [&](double fraction) {
    const double target = fraction * total;
    const auto it = std::lower_bound(ia.begin(), ia.end(), target);  // ia is non-decreasing
    const auto i = static_cast<std::size_t>(it - ia.begin());
    if (i == 0) return m.time(0);
    const double span = ia[i] - ia[i - 1];  // > 0: ia[i-1] < target <= ia[i]
    return m.time(i - 1) + m.dt * (target - ia[i - 1]) / span;
  };
  SignificantDuration d;
  d.t_start = time_at(lo);
  d.t_end = time_at(hi);
  d.duration = d.t_end - d.t_start;
  return d;
}

double cumulative_absolute_velocity(const GroundMotion& m) {
  validate(m);
  double cav = 0.0;
  for (std::size_t i = 0; i + 1 < m.size(); ++i) {
    const double p = m.a[i], q = m.a[i + 1];
    if ((p >= 0.0) == (q >= 0.0) || p == 0.0 || q == 0.0)
      cav += 0.5 * m.dt * (std::abs(p) + std::abs(q));
    else  // a zero inside the step: two triangles of heights |p| and |q|
      cav += 0.5 * m.dt * (p * p + q * q) / (std::abs(p) + std::abs(q));
  }
  return cav;
}

FourierSpectrum fourier_amplitudes(const GroundMotion& m) {
  validate(m);
  const double min_length = 20.0;  // s: df <= 0.05 Hz (Rathje et al. 1998)
  std::size_t n = 1;
  while (n < m.size() || static_cast<double>(n) * m.dt < min_length) n <<= 1;
  std::vector<std::complex<double>> x(n);
  for (std::size_t i = 0; i < m.size(); ++i) x[i] = m.a[i];
  fft(x);
  FourierSpectrum s;
  s.df = 1.0 / (static_cast<double>(n) * m.dt);
  s.amplitude.resize(n / 2 + 1);
  for (std::size_t k = 0; k <= n / 2; ++k) s.amplitude[k] = std::abs(x[k]) * m.dt;
  return s;
}

double mean_period(const FourierSpectrum& s) {
  double num = 0.0, den = 0.0;
  for (std::size_t k = 1; k < s.amplitude.size(); ++k) {
    const double f = static_cast<double>(k) * s.df;
    if (f < 0.25 || f > 20.0) continue;
    const double c2 = s.amplitude[k] * s.amplitude[k];
    num += c2 / f;
    den += c2;
  }
  return den > 0.0 ? num / den : nan;
}

double predominant_frequency(const FourierSpectrum& s) {
  std::size_t at = 0;
  double best = 0.0;
  for (std::size_t k = 1; k < s.amplitude.size(); ++k)
    if (s.amplitude[k] > best) best = s.amplitude[k], at = k;
  return best > 0.0 ? static_cast<double>(at) * s.df : nan;
}

IntensityMeasures intensity_measures(const GroundMotion& m) { return intensity_measures(m, baseline_correct(m)); }

IntensityMeasures intensity_measures(const GroundMotion& m, const CorrectedMotion& c) {
  validate(m);
  IntensityMeasures im;
  const auto [ia, a] = peak(m.a);
  im.pga = a;
  im.pga_g = a / standard_gravity;
  im.t_pga = m.time(ia);
  const auto [iv, v] = peak(c.v);
  im.pgv = v;
  im.t_pgv = m.time(iv);
  const auto [id, d] = peak(c.d);
  im.pgd = d;
  im.t_pgd = m.time(id);
  im.arias = arias_cumulative(m).back();
  if (im.arias > 0.0) im.d5_95 = significant_duration(m);
  im.cav = cumulative_absolute_velocity(m);
  const auto spectrum = fourier_amplitudes(m);
  im.mean_period = mean_period(spectrum);
  im.predominant_frequency = predominant_frequency(spectrum);
  im.acceleration_offset = c.acceleration_offset;
  im.initial_velocity = c.initial_velocity;
  return im;
}

Exceedance exceedance(const GroundMotion& m, double level) {
  validate(m);
  if (!(std::isfinite(level) && level >= 0.0))
    throw ConfigError("", "level", "= " + fmt(level) + " violates level >= 0 (m/s^2)");
  Exceedance e;
  e.level = level;
  // One monotone piece of |a| from p to q over a time span: its time above the level and
  // whether it crosses the level upward.
  const auto piece = [&](double p, double q, double span) {
    if (p > level && q > level)
      e.time_above += span;
    else if (p > level || q > level)
      e.time_above += span * (std::max(p, q) - level) / std::abs(q - p);
    if (p <= level && q > level) ++e.exceedances;
  };
  if (std::abs(m.a[0]) > level) ++e.exceedances;
  for (std::size_t i = 0; i + 1 < m.size(); ++i) {
    const double p = m.a[i], q = m.a[i + 1];
    if ((p > 0.0 && q < 0.0) || (p < 0.0 && q > 0.0)) {
      const double s0 = m.dt * std::abs(p) / (std::abs(p) + std::abs(q));  // the zero
      piece(std::abs(p), 0.0, s0);
      piece(0.0, std::abs(q), m.dt - s0);
    } else {
      piece(std::abs(p), std::abs(q), m.dt);
    }
  }
  e.cycles = 0.5 * static_cast<double>(e.exceedances);
  return e;
}

std::vector<LevelExposure> threshold_exposure(const GroundMotion& m, const physics::Thresholds& th) {
  return {{"Gamma_HL", th.gamma_hl, exceedance(m, th.gamma_hl * standard_gravity)},
          {"Gamma_GEL_im", th.gamma_gel_immersed, exceedance(m, th.gamma_gel_immersed * standard_gravity)}};
}

}  // namespace liquefy::motion
