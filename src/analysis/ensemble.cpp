#include "liquefy/analysis/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <map>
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
// The least-squares slope of v on u; NaN with fewer than two distinct u.
double slope(const std::vector<std::pair<double, double>>& uv) {
  if (uv.size() < 2) return NAN;
  double mu = 0, mv = 0;
  for (const auto& [u, v] : uv) mu += u, mv += v;
  mu /= static_cast<double>(uv.size()), mv /= static_cast<double>(uv.size());
  double suu = 0, suv = 0;
  for (const auto& [u, v] : uv) suu += (u - mu) * (u - mu), suv += (u - mu) * (v - mv);
  // Distinct x spread ln x by far more than rounding: a zero (or rounding-sized) spread is one x.
  return suu > 1e-24 * static_cast<double>(uv.size()) ? suv / suu : NAN;
}
}  // namespace

PowerLaw power_law_exponent(const std::vector<std::vector<std::pair<double, double>>>& groups, double level,
                            int resamples, std::uint64_t rng_seed) {
  // (ln x, ln y) per group, what the log axes can take.
  std::vector<std::vector<std::pair<double, double>>> logs;
  PowerLaw out;
  std::vector<double> xs;
  for (const auto& g : groups) {
    std::vector<std::pair<double, double>> kept;
    for (const auto& [x, y] : g)
      if (std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0)
        kept.emplace_back(std::log(x), std::log(y)), xs.push_back(x);
    if (kept.empty()) continue;
    out.samples += static_cast<long>(kept.size());
    out.replicated += kept.size() > 1;
    logs.push_back(std::move(kept));
  }
  out.groups = static_cast<long>(logs.size());
  std::sort(xs.begin(), xs.end());
  out.distinct_x = static_cast<long>(std::unique(xs.begin(), xs.end()) - xs.begin());
  std::vector<std::pair<double, double>> all;
  for (const auto& g : logs) all.insert(all.end(), g.begin(), g.end());
  out.exponent = slope(all);
  // The interval needs the seeds' scatter at two points at least; a point of one sample is
  // the same in every resample.
  if (!std::isfinite(out.exponent) || resamples < 1 || out.replicated < 2) return out;
  // Resampling n values with replacement has (n - 1) / n of their variance: each group's
  // ln y spread about its mean is widened by sqrt(n / (n - 1)) first, so that three seeds per
  // point give a 95 % interval, not an 89 % one (measured in the tests).
  for (auto& g : logs) {
    if (g.size() < 2) continue;
    const double n = static_cast<double>(g.size());
    double m = 0;
    for (const auto& uv : g) m += uv.second;
    m /= n;
    for (auto& uv : g) uv.second = m + std::sqrt(n / (n - 1)) * (uv.second - m);
  }
  std::mt19937_64 rng(rng_seed);
  std::vector<double> slopes;
  slopes.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    all.clear();
    for (const auto& g : logs) {
      const auto n = static_cast<u128>(g.size());
      for (std::size_t k = 0; k < g.size(); ++k)
        all.push_back(g[static_cast<std::size_t>((static_cast<u128>(rng()) * n) >> 64)]);
    }
    if (const double s = slope(all); std::isfinite(s)) slopes.push_back(s);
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

Realizations realization_groups(const std::vector<Trajectory>& runs) {
  Realizations out;
  std::map<std::string, std::size_t> point_of_key;
  std::map<std::pair<std::size_t, std::string>, std::size_t> first_of_seed;  // (point, seed) -> run
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto key = ensemble_key(runs[i]);
    if (key.empty()) {
      out.points.push_back({{i}, false});
      continue;
    }
    const auto [it, fresh] = point_of_key.emplace(key, out.points.size());
    if (fresh) out.points.push_back({{}, true});
    const auto [seed, first] = first_of_seed.emplace(std::pair{it->second, runs[i].meta.at("seed")}, i);
    if (first)
      out.points[it->second].runs.push_back(i);
    else
      out.duplicates.push_back({i, seed->second, it->second});
  }
  return out;
}

}  // namespace liquefy::analysis
