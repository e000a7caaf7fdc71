// The record laws' registry and their mobilities (equations in the header).
#include "liquefy/motion/record_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/motion/intensity.hpp"

namespace liquefy::motion {
namespace {

double peak(const std::vector<double>& x) {
  double p = 0.0;
  for (double v : x) p = std::max(p, std::abs(v));
  return p;
}

physics::Mobility empty_mobility(const GroundMotion& m, std::string_view law) {
  physics::Mobility out;
  out.t0 = m.t0;
  out.dt = m.dt;
  out.law = std::string(law);
  out.factor.assign(m.size() - 1, 0.0);
  return out;
}

physics::Mobility pgv_envelope(const GroundMotion& m, const CorrectedMotion& c, const RecordLawInputs& in) {
  auto out = empty_mobility(m, "pgv-envelope");
  const double pgv = peak(c.v);
  if (!(pgv > 0.0)) return out;  // a record of zeros: rigid throughout
  const auto env = running_envelope(c.v, envelope_window(m));
  for (std::size_t k = 0; k < out.factor.size(); ++k)
    // t_half(PGV) / t_half(PGV_env): the law's own PGV scaling, so the exponent n applies.
    out.factor[k] = env[k] > 0.0 ? physics::half_life(in.drag, pgv) / physics::half_life(in.drag, env[k]) : 0.0;
  return out;
}

physics::Mobility threshold_gated(const GroundMotion& m, const CorrectedMotion&, const RecordLawInputs& in) {
  auto out = empty_mobility(m, "threshold-gated");
  const double level = in.gamma_hl * standard_gravity;
  const auto env = running_envelope(m.a, envelope_window(m));
  for (std::size_t k = 0; k < out.factor.size(); ++k) out.factor[k] = env[k] > level ? 1.0 : 0.0;
  return out;
}

constexpr std::array<RecordLawInfo, 2> laws{{
    {"pgv-envelope",
     "t_half(t) = (C / PGV_env(t)) (PGV_env / pgv_reference)^(1 - n), PGV_env(t) = max |v| over the dominant period "
     "around t; mobility m = (PGV_env / PGV)^n",
     &pgv_envelope, true},
    {"threshold-gated",
     "fluid (t_half = C / PGV) while A_env(t) = max |a| over the dominant period around t exceeds Gamma_HL g, "
     "rigid (no sinking) otherwise; mobility m = 1 or 0",
     &threshold_gated, false},
}};

}  // namespace

std::span<const RecordLawInfo> record_laws() { return laws; }

const RecordLawInfo* find_record_law(std::string_view name) {
  const auto it = std::find_if(laws.begin(), laws.end(), [&](const RecordLawInfo& l) { return l.name == name; });
  return it == laws.end() ? nullptr : &*it;
}

std::string record_law_choices() {
  std::string s;
  for (const auto& l : laws) s.append(s.empty() ? "" : " | ").append(l.name);
  return s;
}

std::size_t envelope_window(const GroundMotion& m) {
  validate(m);
  const std::size_t intervals = m.size() - 1;
  const double fp = predominant_frequency(fourier_amplitudes(m));
  if (!(std::isfinite(fp) && fp > 0.0)) return intervals;  // no dominant period: the whole record
  const double w = std::round(1.0 / (fp * m.dt));
  if (!(w >= 1.0)) return 1;
  return w >= static_cast<double>(intervals) ? intervals : static_cast<std::size_t>(w);
}

std::vector<double> running_envelope(const std::vector<double>& x, std::size_t window) {
  const std::size_t n = x.size();
  std::vector<double> out(n, 0.0);
  if (n == 0) return out;
  window = std::min(window, n - 1);
  // W_k = samples [s_k, s_k + window], s_k = clamp(k - window / 2, 0, n - 1 - window): a
  // sliding maximum (monotone deque), O(n), since s_k never decreases.
  std::deque<std::size_t> q;  // indices with decreasing |x|
  std::size_t next = 0;       // the next sample to enter
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t half = window / 2;
    const std::size_t s = std::min(k > half ? k - half : 0, n - 1 - window);
    const std::size_t e = s + window;
    for (; next <= e; ++next) {
      while (!q.empty() && std::abs(x[q.back()]) <= std::abs(x[next])) q.pop_back();
      q.push_back(next);
    }
    while (q.front() < s) q.pop_front();
    out[k] = std::abs(x[q.front()]);
  }
  return out;
}

physics::Mobility record_mobility(std::string_view name, const GroundMotion& m, const RecordLawInputs& in) {
  const RecordLawInfo* law = find_record_law(name);
  if (!law)
    throw ConfigError("", "record_law",
                      "= '" + std::string(name) + "' is not a record law: one of " + record_law_choices());
  validate(m);
  return law->mobility(m, baseline_correct(m), in);
}

}  // namespace liquefy::motion
