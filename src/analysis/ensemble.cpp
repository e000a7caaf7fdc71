#include "liquefy/analysis/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace liquefy::analysis {

double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(at));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

// A 128-bit product maps a 64-bit draw onto [0, n) without modulo bias and the same on every
// platform (std::uniform_int_distribution is not specified bit for bit).
__extension__ using u128 = unsigned __int128;

Interval bootstrap_median_interval(const std::vector<double>& values, double level, int resamples,
                                   std::uint64_t rng_seed) {
  if (values.empty() || resamples < 1) return {NAN, NAN};
  std::mt19937_64 rng(rng_seed);
  const auto n = static_cast<u128>(values.size());
  std::vector<double> medians, draw(values.size());
  medians.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    for (auto& x : draw) x = values[static_cast<std::size_t>((static_cast<u128>(rng()) * n) >> 64)];
    medians.push_back(median(draw));
  }
  const double tail = 0.5 * (1.0 - level);
  return {quantile(medians, tail), quantile(medians, 1.0 - tail)};
}

namespace {
// The least-squares slope of ln y on ln x; NaN with fewer than two distinct x.
double log_log_slope(const std::vector<std::pair<double, double>>& xy) {
  if (xy.size() < 2) return NAN;
  double mx = 0, my = 0;
  for (const auto& [x, y] : xy) mx += std::log(x), my += std::log(y);
  mx /= static_cast<double>(xy.size()), my /= static_cast<double>(xy.size());
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : xy) {
    const double dx = std::log(x) - mx;
    sxx += dx * dx, sxy += dx * (std::log(y) - my);
  }
  // Distinct x spread ln x by far more than rounding: a zero (or rounding-sized) spread is one x.
  return sxx > 1e-24 * static_cast<double>(xy.size()) ? sxy / sxx : NAN;
}
}  // namespace

PowerLaw power_law_exponent(const std::vector<std::vector<std::pair<double, double>>>& groups, double level,
                            int resamples, std::uint64_t rng_seed) {
  std::vector<std::vector<std::pair<double, double>>> usable;
  PowerLaw out;
  for (const auto& g : groups) {
    std::vector<std::pair<double, double>> kept;
    for (const auto& [x, y] : g)
      if (std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0) kept.emplace_back(x, y);
    if (kept.empty()) continue;
    out.samples += static_cast<long>(kept.size());
    usable.push_back(std::move(kept));
  }
  out.groups = static_cast<long>(usable.size());
  std::vector<std::pair<double, double>> all;
  for (const auto& g : usable) all.insert(all.end(), g.begin(), g.end());
  out.exponent = log_log_slope(all);
  if (!std::isfinite(out.exponent) || resamples < 1) return out;
  std::mt19937_64 rng(rng_seed);
  std::vector<double> slopes;
  slopes.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    all.clear();
    for (const auto& g : usable) {
      const auto n = static_cast<u128>(g.size());
      for (std::size_t k = 0; k < g.size(); ++k)
        all.push_back(g[static_cast<std::size_t>((static_cast<u128>(rng()) * n) >> 64)]);
    }
    if (const double s = log_log_slope(all); std::isfinite(s)) slopes.push_back(s);
  }
  const double tail = 0.5 * (1.0 - level);
  out.ci = {quantile(slopes, tail), quantile(slopes, 1.0 - tail)};
  return out;
}

double half_settlement_time(const Trajectory& t) {
  if (t.h.size() < 2 || t.t.size() != t.h.size()) return NAN;
  const double h0 = t.h.front(), half = h0 + 0.5 * (t.h.back() - h0);
  if (!(t.h.back() > h0)) return NAN;
  for (std::size_t i = 1; i < t.h.size(); ++i)
    if (t.h[i] >= half) return t.t[i - 1] + (t.t[i] - t.t[i - 1]) * (half - t.h[i - 1]) / (t.h[i] - t.h[i - 1]);
  return NAN;
}

std::string ensemble_key(const Trajectory& t) {
  if (!t.meta.count("seed")) return {};
  // With the effective scene: all of it but what differs per realization, its seed and the
  // packed bed's measured porosity, so runs of one scene file under other overrides (a box
  // width, a grain count, a stiffness) are other grid points, not seeds of one.
  if (const auto& e = t.header.effective_scene) {
    std::string key = "effective_scene;";
    std::istringstream in(e->toml);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("seed = ", 0) != 0 && line.rfind("porosity = ", 0) != 0) key += line + "\n";
    return key;
  }
  // Older runs: the scene file's path and the header's figures.
  std::string key;
  for (const char* k :
       {"scene", "shaking.amplitude_m", "shaking.frequency_Hz", "shaking.duration_s", "bed.count", "bed.saturated",
        "intruder.radius_m", "intruder.density_kg_m3", "floor_moves", "dt_s", "output_interval_s"}) {
    const auto it = t.meta.find(k);
    key += std::string(k) + "=" + (it == t.meta.end() ? std::string("?") : it->second) + ";";
  }
  return key;
}

}  // namespace liquefy::analysis
