#include "liquefy/analysis/run_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::analysis {

RunConditions run_conditions(const Trajectory& t) {
  // The header is typed and range-checked by io's reader; here only what the analysis needs.
  namespace k = header_key;
  const RunHeader& h = t.header;
  std::vector<ConfigProblem> problems;
  if (!h.gamma) problems.push_back(h.missing(k::gamma, "Gamma = PGA/g >= 0"));
  if (!h.frequency) problems.push_back(h.missing(k::frequency, "frequency > 0 Hz"));
  if (!h.pgv) problems.push_back(h.missing(k::pgv, "PGV >= 0 m/s"));
  if (!h.saturated) problems.push_back(h.missing(k::saturated, "true | false"));
  if (!problems.empty()) throw ConfigError(std::move(problems));
  RunConditions c;
  c.gamma = *h.gamma;
  c.frequency = *h.frequency;
  c.pgv = *h.pgv;
  c.saturated = *h.saturated;
  c.porosity = h.porosity;
  c.h_iso_given = h.h_iso_given;
  c.h_iso = h.h_iso;
  c.h0 = h.h0 ? *h.h0 : (t.h.empty() ? 0.0 : t.h.front());
  c.accel_window = h.accel_window.value_or(0.0);
  return c;
}

std::optional<ConfigProblem> unrested_problem(const Trajectory& t, const std::string& allow_flag) {
  const auto& r = t.header.rest;
  if (!r || r->rested) return std::nullopt;
  const auto value = [](const std::optional<double>& x) { return x ? fmt(*x) : std::string("?"); };
  return ConfigProblem{t.header.where(header_key::rested), header_key::rested,
                       "= false: the intruder was not at rest when shaking began (kinetic energies after " +
                           value(r->settle_time) + " s of settling: intruder " + value(r->intruder_ke) +
                           " J, threshold " + value(r->intruder_threshold) + " J; grains " + value(r->grains_ke) +
                           " J, threshold " + value(r->grains_threshold) +
                           " J), so its h0 and sinking are not a rested run's: rerun it with a longer "
                           "dem.settle_time, or pass " +
                           allow_flag + " to use it anyway"};
}

RunClass classify_trajectory(const Trajectory& t, const RegimeCriteria& c) {
  const RunHeader& h = t.header;
  // The run's own statistic when its header has it (`# accel: sd_m_s2 = ...`, sampled every
  // 1e-4 s inside the run, independent of the output interval); otherwise, for runs written
  // before it, the estimate from the rows' ay from accel_window on (the first window of the
  // differenced velocity straddles the start of shaking), which depends on the output interval.
  RunClass r;
  if (h.accel) {
    r = classify_run_sd(t.chi, h.accel->sd, c);
    r.accel_from_run = true;
  } else {
    const double window = h.accel_window.value_or(0.0);
    std::vector<double> ay;
    for (std::size_t i = 0; i < t.ay.size() && i < t.t.size(); ++i)
      if (t.t[i] - t.t.front() >= window) ay.push_back(t.ay[i]);
    r = classify_run(t.chi, ay, c);
  }
  // The shaking it recorded: the duration asked for, unless it stopped early (then its rows').
  const double recorded = t.t.empty() ? 0.0 : t.t.back() - t.t.front();
  const double shaken = h.duration && !h.stopped_early ? std::max(*h.duration, recorded) : recorded;
  if (h.frequency) r.too_short = shorter_than_a_period(shaken, *h.frequency);
  return r;
}

std::string RunAnalysis::summary() const {
  std::string s = source + ": " + cls.label() + (conditions.saturated ? "" : " (dry)") +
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
  a.cls = classify_trajectory(t, o.criteria);
  a.chi_final = t.chi.empty() ? 0.0 : t.chi.back();
  const bool sank = !a.cls.too_short && a.cls.regime != physics::Regime::rigid;
  if (sank && !c.h_iso_given)
    throw ConfigError(
        t.source, "intruder.h_iso_m",
        "is missing from the header: the half-life of a sinking run needs the isostatic depth (m, or none)");
  if (a.cls.too_short) {
    a.half_life.status = HalfLifeStatus::too_short;
    a.half_life.why = "too short: shorter than one shaking period (" + fmt(1.0 / c.frequency, 4) + " s), no regime";
  } else if (!sank) {
    a.half_life.status = HalfLifeStatus::not_sinking;
    a.half_life.why =
        "rigid: chi dropped " + fmt(100 * a.cls.chi_drop, 3) + " % (< " + fmt(100 * o.criteria.chi_drop, 3) + " %)";
  } else if (!c.h_iso) {
    a.half_life.status = HalfLifeStatus::no_isostasy;
    a.half_life.why = "intruder.h_iso_m = none: no isostatic depth to sink towards";
  } else {
    a.half_life = fit_half_life(t.t, t.h, c.h0, o.h_inf_from_final ? t.h.back() : *c.h_iso, o.half_life);
  }
  if (a.half_life.ok() && c.pgv > 0) a.t_half_pgv = a.half_life.t_half * c.pgv;
  if (o.laws) a.laws = compare_laws(t.t, t.h);
  if (a.laws.fitted) {
    if (a.laws.better == Law::exponential)
      a.law = SinkingLaw::exp;
    else
      a.law = sank ? SinkingLaw::slow : SinkingLaw::log;
  }
  return a;
}

bool counts_as_hl(const RunAnalysis& a) { return a.cls.is(physics::Regime::hl) && a.conditions.saturated; }

RunsSummary summarize_runs(const std::vector<RunAnalysis>& runs) {
  RunsSummary s;
  std::vector<double> products;
  for (const auto& a : runs) {
    if (a.cls.too_short)
      ++s.too_short;
    else
      (a.cls.regime == physics::Regime::rigid ? s.rigid : a.cls.regime == physics::Regime::hl ? s.hl : s.gel)++;
    if (!a.conditions.saturated) ++s.dry;
    if (counts_as_hl(a) && a.t_half_pgv) products.push_back(*a.t_half_pgv);
  }
  s.t_half_pgv = spread_of(products);
  return s;
}

RunsSummary summarize_runs(const std::vector<RunAnalysis>& runs, const std::vector<Trajectory>& trajectories) {
  RunsSummary s = summarize_runs(runs);
  // The H.L. sine runs of each grid point, each seed once.
  std::vector<std::vector<std::pair<double, double>>> groups;
  for (const auto& point : realization_groups(trajectories).points) {
    groups.emplace_back();
    for (std::size_t i : point.runs)
      if (i < runs.size() && counts_as_hl(runs[i]) && !trajectories[i].header.motion)
        groups.back().emplace_back(runs[i].conditions.pgv, half_settlement_time(trajectories[i]));
  }
  s.t_50_pgv = power_law_exponent(groups);
  return s;
}

}  // namespace liquefy::analysis
