#include "liquefy/analysis/run_analysis.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::analysis {
namespace {

// Reads meta keys and collects what is wrong with them, each problem at its header line.
class MetaReader {
 public:
  explicit MetaReader(const Trajectory& t) : t_(t) {}

  std::optional<double> number(const std::string& key, bool required, double lo, double hi, const std::string& range) {
    const auto it = t_.meta.find(key);
    if (it == t_.meta.end()) {
      if (required)
        problems_.push_back({t_.source, key, "is missing from the header (a '# section: key = value' line; " + range + ")"});
      return std::nullopt;
    }
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(it->second.c_str(), &end);
    if (it->second.empty() || end != it->second.c_str() + it->second.size() || !std::isfinite(x) || errno == ERANGE) {
      problems_.push_back({where(key), key, "= '" + it->second + "' is not a number (" + range + ")"});
      return std::nullopt;
    }
    if (!(x >= lo && x <= hi)) {
      problems_.push_back({where(key), key, "= " + it->second + " violates " + range});
      return std::nullopt;
    }
    return x;
  }

  std::optional<bool> boolean(const std::string& key) {
    const auto it = t_.meta.find(key);
    if (it == t_.meta.end()) {
      problems_.push_back({t_.source, key, "is missing from the header (true | false)"});
      return std::nullopt;
    }
    if (it->second == "true") return true;
    if (it->second == "false") return false;
    problems_.push_back({where(key), key, "= '" + it->second + "' is not true | false"});
    return std::nullopt;
  }

  [[nodiscard]] bool has(const std::string& key) const { return t_.meta.count(key) != 0; }
  [[nodiscard]] const std::string& text(const std::string& key) const { return t_.meta.at(key); }
  void throw_if_any() {
    if (!problems_.empty()) throw ConfigError(std::move(problems_));
  }

 private:
  [[nodiscard]] std::string where(const std::string& key) const {
    const auto it = t_.meta_line.find(key);
    return it == t_.meta_line.end() ? t_.source : t_.source + ":" + std::to_string(it->second);
  }
  const Trajectory& t_;
  std::vector<ConfigProblem> problems_;
};

constexpr double huge = 1e12;  // bounds of "any finite" ranges

}  // namespace

RunConditions run_conditions(const Trajectory& t) {
  MetaReader m(t);
  RunConditions c;
  const auto gamma = m.number("shaking.gamma", true, 0.0, huge, "Gamma = PGA/g >= 0");
  const auto f = m.number("shaking.frequency_Hz", true, std::numeric_limits<double>::min(), huge, "frequency > 0 Hz");
  const auto pgv = m.number("shaking.pgv_m_s", true, 0.0, huge, "PGV >= 0 m/s");
  const auto sat = m.boolean("bed.saturated");
  const auto h0 = m.number("intruder.h0_m", false, -huge, huge, "h0 finite, in m");
  c.porosity = m.number("bed.porosity", false, 0.0, 1.0, "0 <= porosity <= 1");
  if (m.has("intruder.h_iso_m")) {
    c.h_iso_given = true;
    if (m.text("intruder.h_iso_m") != "none") c.h_iso = m.number("intruder.h_iso_m", true, -huge, huge, "h_iso finite, in m, or none");
  }
  const auto window = m.number("accel_window_s", false, 0.0, huge, "accel_window_s >= 0 s");
  m.throw_if_any();
  c.gamma = *gamma;
  c.frequency = *f;
  c.pgv = *pgv;
  c.saturated = *sat;
  c.h0 = h0 ? *h0 : (t.h.empty() ? 0.0 : t.h.front());
  c.accel_window = window.value_or(0.0);
  return c;
}

std::optional<ConfigProblem> unrested_problem(const Trajectory& t, const std::string& allow_flag) {
  const auto it = t.meta.find("rest.rested");
  if (it == t.meta.end() || it->second == "true") return std::nullopt;
  const auto line = t.meta_line.find("rest.rested");
  const std::string where = line == t.meta_line.end() ? t.source : t.source + ":" + std::to_string(line->second);
  if (it->second != "false") return ConfigProblem{where, "rest.rested", "= '" + it->second + "' is not true | false"};
  const auto value = [&](const std::string& key) {
    const auto v = t.meta.find(key);
    return v == t.meta.end() ? std::string("?") : v->second;
  };
  return ConfigProblem{where, "rest.rested",
                       "= false: the intruder was not at rest when shaking began (kinetic energies after " +
                           value("rest.settle_time_s") + " s of settling: intruder " + value("rest.intruder_ke_J") +
                           " J, threshold " + value("rest.intruder_threshold_J") + " J; grains " +
                           value("rest.grains_ke_J") + " J, threshold " + value("rest.grains_threshold_J") +
                           " J), so its h0 and sinking are not a rested run's: rerun it with a longer "
                           "dem.settle_time, or pass " + allow_flag + " to use it anyway"};
}

RunClass classify_trajectory(const Trajectory& t, double accel_window, const RegimeCriteria& c) {
  // The run's own statistic when its header has it (`# accel: sd_m_s2 = ...`, sampled every
  // 1e-4 s inside the run, independent of the output interval); otherwise, for runs written
  // before it, the estimate from the rows' ay, which depends on the output interval.
  if (t.meta.count("accel.sd_m_s2")) {
    MetaReader m(t);
    const auto sd = m.number("accel.sd_m_s2", true, 0.0, huge, "the acceleration s.d. >= 0 m/s^2");
    m.throw_if_any();
    RunClass r = classify_run_sd(t.chi, *sd, c);
    r.accel_from_run = true;
    return r;
  }
  std::vector<double> ay;
  for (std::size_t i = 0; i < t.ay.size() && i < t.t.size(); ++i)
    if (t.t[i] - t.t.front() >= accel_window) ay.push_back(t.ay[i]);
  return classify_run(t.chi, ay, c);
}

std::string RunAnalysis::summary() const {
  std::string s = source + ": " + std::string(physics::regime_names.name(cls.regime)) + (conditions.saturated ? "" : " (dry)") +
                  ", chi_final = " + fmt(chi_final, 4) + ", accel_sd = " + fmt(cls.accel_sd, 3) + " m/s^2 " +
                  (cls.accel_from_run ? "(the run's own, sampled every 1e-4 s)"
                                      : "(estimated from the CSV rows: the run has no '# accel:' line, so this "
                                        "depends on its output interval)") +
                  "\n";
  s += "  half-life: " + half_life.summary() + "\n";
  s += "  law: " + std::string(sinking_law_names.name(law)) + " (" + laws.summary() + ")";
  if (t_half_pgv) s += "\n  t_half * PGV = " + fmt(*t_half_pgv, 4) + " m";
  return s;
}

RunAnalysis analyze_trajectory(const Trajectory& t, const AnalysisOptions& o) {
  RunAnalysis a;
  a.source = t.source;
  a.conditions = run_conditions(t);
  const auto& c = a.conditions;
  a.cls = classify_trajectory(t, c.accel_window, o.criteria);
  a.chi_final = t.chi.empty() ? 0.0 : t.chi.back();
  const bool sank = a.cls.regime != physics::Regime::rigid;
  if (sank && !c.h_iso_given)
    throw ConfigError(t.source, "intruder.h_iso_m",
                      "is missing from the header: the half-life of a sinking run needs the isostatic depth (m, or none)");
  if (!sank) {
    a.half_life.status = HalfLifeStatus::not_sinking;
    a.half_life.why = "rigid: chi dropped " + fmt(100 * a.cls.chi_drop, 3) + " % (< " + fmt(100 * o.criteria.chi_drop, 3) + " %)";
  } else if (!c.h_iso) {
    a.half_life.status = HalfLifeStatus::no_isostasy;
    a.half_life.why = "intruder.h_iso_m = none: no isostatic depth to sink towards";
  } else {
    a.half_life = fit_half_life(t.t, t.h, c.h0, o.h_inf_from_final ? t.h.back() : *c.h_iso, o.half_life);
  }
  if (a.half_life.ok() && c.pgv > 0) a.t_half_pgv = a.half_life.t_half * c.pgv;
  a.laws = compare_laws(t.t, t.h);
  if (a.laws.fitted) {
    if (a.laws.better == Law::exponential) a.law = SinkingLaw::exp;
    else a.law = sank ? SinkingLaw::slow : SinkingLaw::log;
  }
  return a;
}

}  // namespace liquefy::analysis
