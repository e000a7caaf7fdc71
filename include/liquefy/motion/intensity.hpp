// Intensity measures of a ground motion: the numbers an engineer quotes for a record (PGA,
// PGV, PGD, Arias intensity, significant duration D5-95, CAV, mean period, predominant
// frequency) and, against a level such as Gamma_HL g, how long and how often it is exceeded.
// g = 9.81 m/s^2 (liquefy::standard_gravity) wherever a value is given in g.
#pragma once

#include <vector>

#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"
#include "liquefy/physics/thresholds.hpp"

namespace liquefy::motion {

// Arias intensity I_A(t) = pi / (2 g) int_t0^t a^2 dt' at each sample (trapezoid rule on
// a^2, exact for a sine sampled over whole periods), m/s.
std::vector<double> arias_cumulative(const GroundMotion& m);

// The times where I_A(t) reaches `lo` and `hi` of its total (linear interpolation in the
// cumulative), and their difference: lo = 0.05, hi = 0.95 give Trifunac & Brady's
// significant duration D5-95. Throws ConfigError for a record of zeros, or unless
// 0 <= lo < hi <= 1.
struct SignificantDuration {
  double t_start = 0.0;   // s, I_A = lo I_A(end)
  double t_end = 0.0;     // s, I_A = hi I_A(end)
  double duration = 0.0;  // s, t_end - t_start
};
SignificantDuration significant_duration(const GroundMotion& m, double lo = 0.05, double hi = 0.95);

// Cumulative absolute velocity int |a| dt (m/s), exact for the piecewise-linear a (a sign
// change inside an interval is integrated as two triangles).
double cumulative_absolute_velocity(const GroundMotion& m);

// One-sided Fourier amplitudes |X(f_k)| dt (m/s) of the record zero-padded to N samples (a
// power of two, at least the record and at least 20 s long, so df = 1/(N dt) <= 0.05 Hz as
// Rathje et al. 1998 ask), at f_k = k df for k = 0..N/2.
struct FourierSpectrum {
  double df = 0.0;                // Hz
  std::vector<double> amplitude;  // m/s, at f = k df
};
FourierSpectrum fourier_amplitudes(const GroundMotion& m);

// The mean period of Rathje, Abrahamson & Bray (1998), "Simplified frequency content
// estimates of earthquake ground motions": T_m = sum(C_k^2 / f_k) / sum(C_k^2) over the
// Fourier amplitudes C_k with 0.25 Hz <= f_k <= 20 Hz (s). NaN when none of them is non-zero.
double mean_period(const FourierSpectrum& s);
// The frequency of the largest Fourier amplitude above 0 Hz (Hz), NaN for a record of zeros.
double predominant_frequency(const FourierSpectrum& s);

struct IntensityMeasures {
  double pga = 0.0;                    // m/s^2, max |a| of the motion as given (not the corrected one)
  double pga_g = 0.0;                  // g
  double t_pga = 0.0;                  // s, when
  double pgv = 0.0;                    // m/s, max |v| of the baseline-corrected velocity
  double t_pgv = 0.0;                  // s
  double pgd = 0.0;                    // m, max |d| of the baseline-corrected displacement
  double t_pgd = 0.0;                  // s
  double arias = 0.0;                  // m/s, I_A over the whole motion
  SignificantDuration d5_95;           // s; zeros (not thrown) for a record of zeros
  double cav = 0.0;                    // m/s
  double mean_period = 0.0;            // s, T_m (Rathje); NaN when undefined
  double predominant_frequency = 0.0;  // Hz; NaN when undefined
  double acceleration_offset = 0.0;    // m/s^2, the baseline correction's c1
  double initial_velocity = 0.0;       // m/s, the corrected v(t0)
};
IntensityMeasures intensity_measures(const GroundMotion& m);
// The same, reusing a correction already computed for m.
IntensityMeasures intensity_measures(const GroundMotion& m, const CorrectedMotion& corrected);

// How the motion exceeds `level` (m/s^2, >= 0) in absolute value: the time with |a| > level
// (on the piecewise-linear a, exact), the number of exceedances (the upcrossings of |a|
// through the level, counting one if it starts above: each positive or negative excursion
// is one, so a sine above the level has two per period), and cycles = exceedances / 2.
struct Exceedance {
  double level = 0.0;       // m/s^2
  double time_above = 0.0;  // s
  long exceedances = 0;     // half-cycles
  double cycles = 0.0;      // exceedances / 2
};
Exceedance exceedance(const GroundMotion& m, double level);

// The record against a scene's two accelerations, Gamma_HL g and Gamma_GEL_im g: how long and
// how often |a| exceeds each (`motion --scene` and `thresholds` with a record: one
// implementation). In that order.
struct LevelExposure {
  const char* name = "";  // "Gamma_HL", "Gamma_GEL_im"
  double gamma = 0.0;     // 1, the boundary (the level is gamma g)
  Exceedance e;
};
std::vector<LevelExposure> threshold_exposure(const GroundMotion& m, const physics::Thresholds& th);

}  // namespace liquefy::motion
