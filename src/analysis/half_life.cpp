// The half-life procedure and the law comparison (half_life.hpp states the criteria). GSL
// does the regressions of whole series; the search for the longest straight window (up to
// candidate_ends windows per h_inf, 16 h_inf when the first is not straight) fits each window
// from prefix sums in O(1) instead (WindowFits): GSL's pass per window made that search 52 % of
// a 27-run `fit`'s CPU.
#include "liquefy/analysis/half_life.hpp"

#include <gsl/gsl_fit.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "liquefy/core/units.hpp"

namespace liquefy::analysis {
namespace {

struct LineFit {
  double c0 = 0.0, c1 = 0.0;  // y = c0 + c1 x
  double sd_c1 = 0.0;
  double r = 0.0;
  double sumsq = 0.0;
  bool ok = false;  // finite, at least 3 points
};

LineFit fit_line(std::span<const double> x, std::span<const double> y, bool with_r = true) {
  LineFit f;
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 3) return f;
  double cov00 = 0, cov01 = 0, cov11 = 0;
  if (gsl_fit_linear(x.data(), 1, y.data(), 1, n, &f.c0, &f.c1, &cov00, &cov01, &cov11, &f.sumsq) != 0) return f;
  f.r = with_r ? gsl_stats_correlation(x.data(), 1, y.data(), 1, n) : 0.0;
  f.sd_c1 = std::sqrt(std::max(0.0, cov11));
  f.ok = std::isfinite(f.c0) && std::isfinite(f.c1) && std::isfinite(f.r) && std::isfinite(f.sumsq);
  return f;
}

// Samples [0, end) of ln H for one h_inf, keeping only those where H > 0 (ln H exists).
struct LogH {
  std::vector<double> t, ln_h;
};
LogH log_h(std::span<const double> t, std::span<const double> h, double h0, double h_inf, std::size_t end) {
  LogH out;
  const double scale = h_inf - h0;
  for (std::size_t i = 0; i < end; ++i) {
    const double big_h = (h_inf - h[i]) / scale;
    if (big_h > 0) {
      out.t.push_back(t[i]);
      out.ln_h.push_back(std::log(big_h));
    }
  }
  return out;
}

// Least-squares lines over windows [a, b) of one series in O(1) each, from prefix sums of
// x, y, x^2, y^2 and x y taken about the series' first point (x - x_0, y - y_0, so the sums'
// rounding stays near that of the centred sums GSL forms: a window's variance is never below
// 1/30 of its mean square here, runs starting at t = 0 and ln H at 0). The same LineFit as
// fit_line to about 1e-13 relative.
class WindowFits {
 public:
  explicit WindowFits(const LogH& lh) : x0_(lh.t.empty() ? 0.0 : lh.t[0]), y0_(lh.ln_h.empty() ? 0.0 : lh.ln_h[0]) {
    const std::size_t n = lh.t.size();
    s_.assign(n + 1, {});
    for (std::size_t i = 0; i < n; ++i) {
      const double x = lh.t[i] - x0_, y = lh.ln_h[i] - y0_;
      const Sums& p = s_[i];
      s_[i + 1] = {p.x + x, p.y + y, p.xx + x * x, p.yy + y * y, p.xy + x * y};
    }
  }
  [[nodiscard]] LineFit fit(std::size_t a, std::size_t b, bool with_r = true) const {
    LineFit f;
    if (b < a + 3) return f;
    const double n = static_cast<double>(b - a);
    const Sums& lo = s_[a];
    const Sums& hi = s_[b];
    const double mx = (hi.x - lo.x) / n, my = (hi.y - lo.y) / n;
    const double sxx = (hi.xx - lo.xx) - n * mx * mx, syy = (hi.yy - lo.yy) - n * my * my;
    const double sxy = (hi.xy - lo.xy) - n * mx * my;
    if (!(sxx > 0.0)) return f;
    f.c1 = sxy / sxx;
    f.c0 = (my + y0_) - f.c1 * (mx + x0_);
    f.sumsq = std::max(0.0, syy - f.c1 * sxy);
    f.sd_c1 = std::sqrt(f.sumsq / (n - 2.0) / sxx);
    f.r = with_r ? (syy > 0.0 ? sxy / std::sqrt(sxx * syy) : 0.0) : 0.0;
    f.ok = std::isfinite(f.c0) && std::isfinite(f.c1) && std::isfinite(f.r) && std::isfinite(f.sumsq);
    return f;
  }

 private:
  struct Sums {
    double x = 0, y = 0, xx = 0, yy = 0, xy = 0;
  };
  double x0_, y0_;
  std::vector<Sums> s_;
};

// Number of leading samples with H > 0 for this h_inf: the window cannot run past the first
// sample at or beyond h_inf (ln H does not exist there, and noise around h_inf is not a law).
std::size_t positive_prefix(std::span<const double> h, double h0, double h_inf) {
  std::size_t m = 0;
  while (m < h.size() && (h_inf - h[m]) / (h_inf - h0) > 0) ++m;
  return m;
}

// Criterion 2b: the slopes of the window's first and second halves (in time) agree within
// max_slope_change. A correlation alone accepts a long window whose tail has flattened (h_inf
// too deep: ln H levels off at ln(eps)) because the straight start dominates r.
bool halves_agree(const LogH& lh, const WindowFits& fits, std::size_t end, const HalfLifeOptions& o) {
  const double mid_t = 0.5 * (lh.t[0] + lh.t[end - 1]);
  const auto mid = static_cast<std::size_t>(
      std::lower_bound(lh.t.begin(), lh.t.begin() + static_cast<std::ptrdiff_t>(end), mid_t) - lh.t.begin());
  if (mid < 3 || end - mid < 3) return false;
  const auto a = fits.fit(0, mid, false);
  const auto b = fits.fit(mid, end, false);
  if (!a.ok || !b.ok || !(a.c1 < 0)) return false;
  return std::abs(b.c1 - a.c1) <= o.max_slope_change * std::abs(a.c1);
}

// Criterion 2 of the header: the longest straight window [0, end) for this h_inf, or 0.
std::size_t longest_straight_window(std::span<const double> t, std::span<const double> h, double h0, double h_inf,
                                    const HalfLifeOptions& o) {
  const std::size_t m = positive_prefix(h, h0, h_inf);
  if (m < 3) return 0;
  const auto lh = log_h(t, h, h0, h_inf, m);  // all m samples: H > 0 on the prefix
  const WindowFits fits(lh);
  std::size_t first = 2;  // end index (exclusive) of the shortest window allowed
  while (first < m && t[first] - t[0] < o.min_window) ++first;
  if (t[first < m ? first : m - 1] - t[0] < o.min_window) return 0;
  const std::size_t shortest = first + 1;
  const std::size_t span = m - shortest;
  const int steps = std::max(1, o.candidate_ends - 1);
  for (int k = steps; k >= 0; --k) {
    const std::size_t end = shortest + span * static_cast<std::size_t>(k) / static_cast<std::size_t>(steps);
    const auto f = fits.fit(0, end);
    if (f.ok && f.c1 < 0 && std::abs(f.r) >= o.min_abs_r && halves_agree(lh, fits, end, o)) return end;
    if (span == 0) break;
  }
  return 0;
}

double grid_h_inf(double h_iso, const HalfLifeOptions& o, int k) {
  const double lo = (1.0 - o.h_inf_spread) * h_iso, hi = (1.0 + o.h_inf_spread) * h_iso;
  return o.h_inf_count == 1 ? h_iso : lo + (hi - lo) * k / (o.h_inf_count - 1);
}

struct Candidate {
  double h_inf = 0.0;
  LineFit fit;
  long points = 0;
};

// Criterion 3: on the window [0, end), the h_inf of the grid with the best |r| (sinking only).
std::optional<Candidate> best_h_inf(std::span<const double> t, std::span<const double> h, double h0, double h_iso,
                                    std::size_t end, const HalfLifeOptions& o) {
  std::optional<Candidate> best;
  for (int k = 0; k < o.h_inf_count; ++k) {
    const double h_inf = grid_h_inf(h_iso, o, k);
    if (!(h_inf > h0)) continue;  // the intruder would have to rise to reach it
    const auto lh = log_h(t, h, h0, h_inf, end);
    if (lh.t.size() < 3 || lh.t.back() - lh.t.front() < o.min_window) continue;
    const auto f = fit_line(lh.t, lh.ln_h);
    if (!f.ok || !(f.c1 < 0)) continue;
    if (!best || std::abs(f.r) > std::abs(best->fit.r)) best = Candidate{h_inf, f, static_cast<long>(lh.t.size())};
  }
  return best;
}

HalfLifeResult failed(HalfLifeStatus s, std::string why) {
  HalfLifeResult r;
  r.status = s;
  r.why = std::move(why);
  return r;
}

}  // namespace

Problems HalfLifeOptions::problems() const {
  Problems out;
  if (!(min_window > 0 && std::isfinite(min_window)))
    out.push_back({"", "min_window", "= " + fmt(min_window) + " violates min_window > 0 s"});
  if (h_inf_count < 1 || h_inf_count > 1000)
    out.push_back({"", "h_inf_count", "= " + std::to_string(h_inf_count) + " violates 1 <= h_inf_count <= 1000"});
  if (!(h_inf_spread >= 0 && h_inf_spread < 1))
    out.push_back({"", "h_inf_spread", "= " + fmt(h_inf_spread) + " violates 0 <= h_inf_spread < 1"});
  if (!(min_abs_r > 0 && min_abs_r <= 1))
    out.push_back({"", "min_abs_r", "= " + fmt(min_abs_r) + " violates 0 < min_abs_r <= 1"});
  if (!(max_slope_change >= 0 && std::isfinite(max_slope_change)))
    out.push_back({"", "max_slope_change", "= " + fmt(max_slope_change) + " violates 0 <= max_slope_change < inf"});
  if (!(min_sinking > 0 && min_sinking < 1))
    out.push_back({"", "min_sinking", "= " + fmt(min_sinking) + " violates 0 < min_sinking < 1"});
  if (candidate_ends < 1)
    out.push_back({"", "candidate_ends", "= " + std::to_string(candidate_ends) + " violates candidate_ends >= 1"});
  return out;
}

std::string HalfLifeResult::summary() const {
  if (!ok()) return std::string(half_life_status_names.name(status)) + ": " + why;
  return "t_half = " + fmt(t_half, 4) + " s (lambda = " + fmt(lambda, 4) + " +- " + fmt(lambda_sd, 2) +
         " 1/s, h_inf = " + fmt(h_inf, 5) + " m, r = " + fmt(r, 5) + ", window " + fmt(window_start, 4) + ".." +
         fmt(window_end, 4) + " s, " + std::to_string(points) + " points)";
}

HalfLifeResult fit_half_life(std::span<const double> t, std::span<const double> h, double h0, double h_iso,
                             const HalfLifeOptions& o) {
  // Bad options are the caller's error, not a property of the run: never a status.
  if (auto bad = o.problems(); !bad.empty()) throw ConfigError(prefixed(std::move(bad), "half_life."));
  if (t.size() != h.size()) return failed(HalfLifeStatus::too_short, "t and h differ in length");
  if (!std::isfinite(h_iso)) return failed(HalfLifeStatus::no_isostasy, "no isostatic depth h_iso to sink towards");
  if (t.size() < 3 || t.back() - t.front() < o.min_window)
    return failed(HalfLifeStatus::too_short, "the run lasts " + fmt(t.empty() ? 0.0 : t.back() - t.front(), 4) +
                                                 " s, shorter than the " + fmt(o.min_window, 3) + " s window");
  if (!(h_iso > h0))
    return failed(HalfLifeStatus::not_sinking,
                  "h0 = " + fmt(h0, 5) + " m is not above h_iso = " + fmt(h_iso, 5) + " m: nothing to sink towards");
  // Sinking at all: H (with h_inf = h_iso) must have fallen by min_sinking somewhere.
  const double h_max = *std::max_element(h.begin(), h.end());
  if ((h_max - h0) / (h_iso - h0) < o.min_sinking)
    return failed(HalfLifeStatus::not_sinking, "sank at most " + fmt(100 * (h_max - h0) / (h_iso - h0), 3) +
                                                   " % of the way to h_iso (< " + fmt(100 * o.min_sinking, 3) + " %)");

  std::size_t end = longest_straight_window(t, h, h0, h_iso, o);
  if (end == 0)  // not straight with h_inf = h_iso: the longest window any h_inf of the grid allows
    for (int k = 0; k < o.h_inf_count; ++k)
      end = std::max(end, longest_straight_window(t, h, h0, grid_h_inf(h_iso, o, k), o));
  if (end == 0)
    return failed(HalfLifeStatus::not_straight,
                  "ln H is not straight (|r| >= " + fmt(o.min_abs_r, 4) + ") over any window of >= " +
                      fmt(o.min_window, 3) + " s for h_inf within " + fmt(100 * o.h_inf_spread, 3) + " % of h_iso");
  std::optional<Candidate> best = best_h_inf(t, h, h0, h_iso, end, o);
  for (int round = 1; best && round < 4; ++round) {
    const std::size_t next = longest_straight_window(t, h, h0, best->h_inf, o);
    if (next == 0 || next == end) break;
    auto again = best_h_inf(t, h, h0, h_iso, next, o);
    if (!again) break;  // keep the last window that gave a fit
    end = next;
    best = again;
  }
  if (!best)
    return failed(HalfLifeStatus::not_straight, "no h_inf of the grid gives a sinking straight line on the window");
  HalfLifeResult r;
  r.status = HalfLifeStatus::ok;
  r.lambda = -best->fit.c1;
  r.lambda_sd = best->fit.sd_c1;
  r.t_half = std::log(2.0) / r.lambda;
  r.h_inf = best->h_inf;
  r.r = best->fit.r;
  r.window_start = t[0];
  r.window_end = t[end - 1];
  r.points = best->points;
  if (std::abs(r.r) < o.min_abs_r) {
    r.status = HalfLifeStatus::not_straight;
    r.why = "best |r| = " + fmt(std::abs(r.r), 4) + " < " + fmt(o.min_abs_r, 4) + " on the window";
  }
  return r;
}

std::string LawComparison::summary() const {
  if (!fitted) return "laws not fitted (fewer than 4 samples or h constant)";
  return std::string(law_names.name(better)) + " fits better: R^2 exp " + fmt(r2_exp, 5) +
         " (lambda = " + fmt(lambda, 4) + " 1/s), log " + fmt(r2_log, 5) + " (t0 = " + fmt(t0, 4) + " s)";
}

LawComparison compare_laws(std::span<const double> t, std::span<const double> h, int grid) {
  LawComparison c;
  const std::size_t n = std::min(t.size(), h.size());
  if (n < 4 || grid < 2) return c;
  const std::vector<double> y(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(n));
  const double tss = gsl_stats_tss(y.data(), 1, n);
  const double length = t[n - 1] - t[0];
  if (!(tss > 0) || !(length > 0)) return c;
  std::vector<double> x(n);
  // Best of a log-spaced grid of the nonlinear parameter p in [lo, hi], a and b linear.
  const auto best_over = [&](double lo, double hi, auto&& regressor, double& p_best) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < grid; ++k) {
      const double p = lo * std::pow(hi / lo, static_cast<double>(k) / (grid - 1));
      for (std::size_t i = 0; i < n; ++i) x[i] = regressor(t[i] - t[0], p);
      const auto f = fit_line(x, y, false);
      if (f.ok && f.sumsq < best) best = f.sumsq, p_best = p;
    }
    return best;
  };
  c.rss_exp = best_over(
      0.01 / length, 1000.0 / length, [](double s, double lambda) { return std::exp(-lambda * s); }, c.lambda);
  c.rss_log = best_over(
      1e-4 * length, 100.0 * length, [](double s, double t0) { return std::log(s + t0); }, c.t0);
  if (!std::isfinite(c.rss_exp) || !std::isfinite(c.rss_log)) return c;
  c.r2_exp = 1.0 - c.rss_exp / tss;
  c.r2_log = 1.0 - c.rss_log / tss;
  c.better = c.rss_log < c.rss_exp ? Law::logarithmic : Law::exponential;
  c.fitted = true;
  return c;
}

std::vector<double> scaled_time(std::span<const double> t, double pgv) {
  std::vector<double> out(t.size());
  std::transform(t.begin(), t.end(), out.begin(), [pgv](double x) { return x * pgv; });
  return out;
}

Spread spread_of(std::vector<double> v) {
  Spread s;
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.count = static_cast<long>(v.size());
  s.median = gsl_stats_median_from_sorted_data(v.data(), 1, v.size());
  s.q1 = gsl_stats_quantile_from_sorted_data(v.data(), 1, v.size(), 0.25);
  s.q3 = gsl_stats_quantile_from_sorted_data(v.data(), 1, v.size(), 0.75);
  s.min = v.front();
  s.max = v.back();
  return s;
}

}  // namespace liquefy::analysis
