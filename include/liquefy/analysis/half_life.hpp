// Sinking laws of a measured trajectory (DESIGN.md section 1, "Measured trajectories"): the
// paper's half-life procedure, automated, and the exponential-versus-logarithmic comparison
// that marks *slow liquefaction*. Pure functions on samples; no I/O.
//
// Half-life (paper, sec. "Exponential relaxation and characteristic time"): with
// H(t) = (h_inf - h(t)) / (h_inf - h0), ln H is straight in t for an exponential approach to
// h_inf and t_half = ln 2 / lambda from its slope -lambda. The paper picks the straight
// stretch by eye (at least 3 s), then regresses ln H on t for 15 values of h_inf spread
// evenly over h_iso -15 % .. +15 % and keeps the best correlation. Automated here as:
//  1. the window always starts at the first sample (shaking starts there; the paper's plots
//     are straight from t = 0) and ends at the last sample before H first drops to <= 0;
//  2. it is the LONGEST such window, ending at one of ~100 candidate ends at least
//     `min_window` after the start, over which ln H is straight: the correlation of ln H
//     with t satisfies |r| >= `min_abs_r` (0.99 by default: r^2 >= 0.98, at most 2 % of the
//     variance of ln H left to curvature and noise) AND the slopes of ln H fitted to the
//     window's first and second halves differ by at most `max_slope_change` (10 %) of the
//     first: r alone accepts a tail that has levelled off, which the halves do not;
//  3. the window is chosen first with h_inf = h_iso (the paper's picture), the 15 h_inf are
//     regressed on it (gsl_fit_linear) and the best |r| kept; the window is then re-chosen
//     for that h_inf and the 15 regressions repeated, until the window no longer changes
//     (at most 4 rounds).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/core/names.hpp"

namespace liquefy::analysis {

struct HalfLifeOptions {
  double min_window = 3.0;                  // s, the paper's shortest straight stretch; shorter runs: too_short
  int h_inf_count = 15;                     // values of h_inf tried (paper: 15)
  double h_inf_spread = 0.15;               // 1, h_inf from (1 - spread) h_iso to (1 + spread) h_iso (paper: 15 %)
  double min_abs_r = 0.99;                  // 1, ln H counts as straight when |r| >= this
  double max_slope_change = 0.1;            // 1, and the slopes of its two halves differ by at most this fraction
  double min_sinking = 0.05;                // 1, a run whose H never drops below 1 - this is not sinking
  int candidate_ends = 100;                 // window ends tried: the window's length resolved to 1 % of the run
                                            // (cost: up to 15 x this many regressions when no window is straight)
  [[nodiscard]] Problems problems() const;  // empty when valid; fit_half_life throws them as a ConfigError
};

enum class HalfLifeStatus { ok, too_short, not_sinking, not_straight, no_isostasy };
inline constexpr auto half_life_status_names = make_names(
    std::pair{HalfLifeStatus::ok, "ok"}, std::pair{HalfLifeStatus::too_short, "too_short"},
    std::pair{HalfLifeStatus::not_sinking, "not_sinking"}, std::pair{HalfLifeStatus::not_straight, "not_straight"},
    std::pair{HalfLifeStatus::no_isostasy, "no_isostasy"});

struct HalfLifeResult {
  HalfLifeStatus status = HalfLifeStatus::not_sinking;
  std::string why;            // one sentence when status != ok
  double t_half = 0.0;        // s, ln 2 / lambda (ok only)
  double lambda = 0.0;        // 1/s, -slope of ln H on t
  double lambda_sd = 0.0;     // 1/s, the regression's standard error of the slope
  double h_inf = 0.0;         // m, the h_inf kept
  double r = 0.0;             // 1, correlation of ln H with t on the window (negative: sinking)
  double window_start = 0.0;  // s
  double window_end = 0.0;    // s
  long points = 0;            // samples in the regression
  [[nodiscard]] bool ok() const { return status == HalfLifeStatus::ok; }
  [[nodiscard]] std::string summary() const;  // one line, e.g. "t_half = 1.7 s (lambda = ...)"
};

// t (s, strictly increasing), h (m, immersed depth), h0 (m, depth at rest), h_iso (m, isostatic
// depth). Never throws for data: a run that cannot give a half-life gets a status and a why.
HalfLifeResult fit_half_life(std::span<const double> t, std::span<const double> h, double h0, double h_iso,
                             const HalfLifeOptions& options = {});

// Exponential versus logarithmic law, both fitted to h(t) over the whole run by least squares
// with three parameters each, so their residual sums compare directly:
//   exponential  h = a + b exp(-lambda (t - t_first))
//   logarithmic  h = a + b ln(t - t_first + t0),  t0 > 0
// a, b by linear regression (gsl_fit_linear) for each lambda (resp. t0) on a log-spaced grid
// of `grid` values, lambda from 0.01/T to 1000/T and t0 from 1e-4 T to 100 T (T the run's
// length); the best of each grid is kept. R^2 = 1 - RSS/TSS.
enum class Law { exponential, logarithmic };
inline constexpr auto law_names = make_names(std::pair{Law::exponential, "exp"}, std::pair{Law::logarithmic, "log"});

struct LawComparison {
  Law better = Law::exponential;        // the smaller residual sum of squares (exponential on a tie)
  double rss_exp = 0.0, rss_log = 0.0;  // m^2
  double r2_exp = 0.0, r2_log = 0.0;    // 1
  double lambda = 0.0;                  // 1/s, of the exponential
  double t0 = 0.0;                      // s, of the logarithm
  bool fitted = false;                  // false: fewer than 4 samples or h constant
  [[nodiscard]] std::string summary() const;
};
LawComparison compare_laws(std::span<const double> t, std::span<const double> h, int grid = 200);

// The master-curve abscissa t * PGV (m): runs of different A, f collapse on chi(t PGV).
std::vector<double> scaled_time(std::span<const double> t, double pgv);

// Median, quartiles and extremes of a set of values (for summaries); count 0 when empty.
struct Spread {
  long count = 0;
  double median = 0.0, q1 = 0.0, q3 = 0.0, min = 0.0, max = 0.0;
};
Spread spread_of(std::vector<double> values);

}  // namespace liquefy::analysis
