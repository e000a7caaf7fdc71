// `liquefy analyze PATH...`: the paper's analysis of measured runs (DEM sweeps, experiments),
// one table row per run: regime, chi at the end, acceleration s.d., half-life, t_half * PGV,
// sinking law; then the count per regime and the spread of t_half * PGV over the H.L. runs.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "liquefy/analysis/ensemble.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/io/analyzed_runs.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/trajectory_reader.hpp"

namespace liquefy::cli {
namespace {

using analysis::RunAnalysis;

std::string opt(const std::optional<double>& x, int digits = 4) { return x ? fmt(*x, digits) : "-"; }
std::string csv_num(const std::optional<double>& x) { return x ? fmt(*x, 9) : ""; }
std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The half-life figures exist only when the procedure gave a fit (ok, or a best fit that was
// not straight enough: its r is still worth seeing).
bool has_fit(const RunAnalysis& a) {
  return a.half_life.ok() || (a.half_life.status == analysis::HalfLifeStatus::not_straight && a.half_life.points > 0);
}
std::optional<double> t_half(const RunAnalysis& a) {
  return a.half_life.ok() ? std::optional(a.half_life.t_half) : std::nullopt;
}
std::optional<double> r_of(const RunAnalysis& a) { return has_fit(a) ? std::optional(a.half_life.r) : std::nullopt; }
// The regime, or too_short for a run shorter than one shaking period (no regime).
std::string regime_of(const RunAnalysis& a) { return a.cls.label(); }
using analysis::counts_as_hl;

const char* csv_columns =
    "file,saturated,gamma,f_Hz,pgv_m_s,regime,chi_final,chi_drop,accel_sd_m_s2,t_half_s,t_half_pgv_m,h_inf_m,r,"
    "window_start_s,window_end_s,law,r2_exp,r2_log,half_life_status,seed,ensemble_seeds,"
    "t_half_pgv_median_m,t_half_pgv_ci_lo_m,t_half_pgv_ci_hi_m,t_50_median_s,t_50_ci_lo_s,t_50_ci_hi_s,"
    "h_final_over_iso_median,h_final_over_iso_ci_lo,h_final_over_iso_ci_hi,share_rigid,share_hl,share_gel\n";

// A grid point's realizations (runs with one ensemble key and >= 2 seeds): the median and
// bootstrap 95 % interval of each figure over the seeds that have it, and the regime shares.
struct Stat {
  long count = 0;
  double median = NAN;
  analysis::Interval ci{NAN, NAN};
};
Stat stat_of(const std::vector<double>& v) {
  std::vector<double> finite;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  if (finite.empty()) return {};
  return {static_cast<long>(finite.size()), analysis::median(finite), analysis::bootstrap_median_interval(finite)};
}
struct Ensemble {
  std::vector<std::size_t> members;  // indices into the runs
  long seeds = 0;                    // distinct seeds among them
  // Members whose seed an earlier member already has (a run copied into two directories):
  // counted once, so a copy does not narrow the interval. "FILE (seed N, as FILE)".
  std::vector<std::string> duplicates;
  Stat t_half_pgv, t_50, h_over_iso;
  double share_rigid = 0, share_hl = 0, share_gel = 0;
};

// Per run, its ensemble (none when it is alone or all its runs have one seed): the grid
// points of analysis::realization_groups with two seeds or more; a duplicate run belongs to
// its point's ensemble and is named, not counted.
std::vector<std::optional<std::size_t>> group_ensembles(const std::vector<RunAnalysis>& runs,
                                                        const std::vector<analysis::Trajectory>& traj,
                                                        std::vector<Ensemble>& out) {
  std::vector<std::optional<std::size_t>> of(runs.size());
  const auto groups = analysis::realization_groups(traj);
  for (std::size_t k = 0; k < groups.points.size(); ++k) {
    const auto& point = groups.points[k];
    if (!point.keyed || point.runs.size() < 2) continue;
    Ensemble e;
    e.members = point.runs;
    e.seeds = static_cast<long>(point.runs.size());
    std::vector<double> thp, t50, hiso;
    long rigid = 0, hl = 0, gel = 0;
    for (std::size_t i : point.runs) {
      const auto& a = runs[i];
      thp.push_back(a.t_half_pgv.value_or(NAN));
      t50.push_back(analysis::half_settlement_time(traj[i]));
      hiso.push_back(a.conditions.h_iso && !traj[i].h.empty() ? traj[i].h.back() / *a.conditions.h_iso : NAN);
      if (!a.cls.too_short)
        (a.cls.regime == physics::Regime::rigid ? rigid : a.cls.regime == physics::Regime::hl ? hl : gel)++;
    }
    for (const auto& d : groups.duplicates)
      if (d.point == k) {
        e.members.push_back(d.run);
        e.duplicates.push_back(runs[d.run].source + " (seed " + traj[d.run].meta.at("seed") + ", as " +
                               runs[d.first].source + ")");
      }
    e.t_half_pgv = stat_of(thp);
    e.t_50 = stat_of(t50);
    e.h_over_iso = stat_of(hiso);
    const double n = static_cast<double>(e.seeds);
    e.share_rigid = rigid / n, e.share_hl = hl / n, e.share_gel = gel / n;
    for (std::size_t i : e.members) of[i] = out.size();
    out.push_back(std::move(e));
  }
  return of;
}

std::string csv_stat(const Stat& s) {
  auto n = [](double x) { return std::isfinite(x) ? fmt(x, 9) : std::string(); };
  return n(s.median) + ',' + n(s.ci.lo) + ',' + n(s.ci.hi);
}

void write_csv_row(std::ostream& os, const RunAnalysis& a, const analysis::Trajectory& t, const Ensemble* e) {
  const auto& c = a.conditions;
  const bool fit = has_fit(a);
  os << csv_text(a.source) << ',' << (c.saturated ? "true" : "false") << ',' << fmt(c.gamma, 9) << ','
     << fmt(c.frequency, 9) << ',' << fmt(c.pgv, 9) << ',' << regime_of(a) << ',' << fmt(a.chi_final, 9) << ','
     << fmt(a.cls.chi_drop, 9) << ',' << fmt(a.cls.accel_sd, 9) << ',' << csv_num(t_half(a)) << ','
     << csv_num(a.t_half_pgv) << ',' << csv_num(fit ? std::optional(a.half_life.h_inf) : std::nullopt) << ','
     << csv_num(r_of(a)) << ',' << csv_num(fit ? std::optional(a.half_life.window_start) : std::nullopt) << ','
     << csv_num(fit ? std::optional(a.half_life.window_end) : std::nullopt) << ','
     << analysis::sinking_law_names.name(a.law) << ','
     << csv_num(a.laws.fitted ? std::optional(a.laws.r2_exp) : std::nullopt) << ','
     << csv_num(a.laws.fitted ? std::optional(a.laws.r2_log) : std::nullopt) << ','
     << analysis::half_life_status_names.name(a.half_life.status) << ',';
  const auto seed = t.meta.find("seed");
  os << (seed == t.meta.end() ? std::string() : seed->second) << ',';
  if (e)
    os << e->seeds << ',' << csv_stat(e->t_half_pgv) << ',' << csv_stat(e->t_50) << ',' << csv_stat(e->h_over_iso)
       << ',' << fmt(e->share_rigid, 6) << ',' << fmt(e->share_hl, 6) << ',' << fmt(e->share_gel, 6) << '\n';
  else
    os << ",,,,,,,,,,,,\n";
}

io::JsonObject json_of(const RunAnalysis& a) {
  const auto& c = a.conditions;
  const bool fit = has_fit(a);
  const auto when = [&](bool b, double x) { return b ? std::optional(x) : std::nullopt; };
  io::JsonObject j;
  j.add("file", a.source)
      .add("saturated", c.saturated)
      .add("gamma", c.gamma)
      .add("f_Hz", c.frequency)
      .add("pgv_m_s", c.pgv)
      .add("regime", regime_of(a))
      .add("chi_final", a.chi_final)
      .add("chi_drop", a.cls.chi_drop)
      .add("accel_sd_m_s2", a.cls.accel_sd)
      .add("accel_sd_from", std::string(a.cls.accel_from_run ? "run" : "csv_rows"))
      .add("t_half_s", t_half(a))
      .add("t_half_pgv_m", a.t_half_pgv)
      .add("h_inf_m", when(fit, a.half_life.h_inf))
      .add("r", r_of(a))
      .add("window_start_s", when(fit, a.half_life.window_start))
      .add("window_end_s", when(fit, a.half_life.window_end))
      .add("law", std::string(analysis::sinking_law_names.name(a.law)))
      .add("r2_exp", when(a.laws.fitted, a.laws.r2_exp))
      .add("r2_log", when(a.laws.fitted, a.laws.r2_log))
      .add("half_life_status", std::string(analysis::half_life_status_names.name(a.half_life.status)))
      .add("half_life_why", a.half_life.why);
  return j;
}

// The master curve: every H.L. run's chi against t * PGV, coloured on one scale by its PGV
// (the runs are ordered by it: a colour bar, not a key of a dozen names).
void plot_master_curve(const std::string& path, const std::vector<RunAnalysis>& runs,
                       const std::vector<analysis::Trajectory>& trajectories) {
  io::XYChart chart;
  chart.title = "master curve: chi against t * PGV, H.L. runs, coloured by PGV";
  chart.x_label = "t * PGV (m)";
  chart.y_label = "chi, normalized emerged volume (1)";
  chart.key = io::KeyPlace::none;
  chart.color_scale = "PGV (m/s)";
  chart.log_color_scale = true;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (counts_as_hl(runs[i])) {
      auto s = io::make_series(
          std::filesystem::path(runs[i].source).stem().string() + " (PGV " + fmt(runs[i].conditions.pgv, 3) + " m/s)",
          analysis::scaled_time(trajectories[i].t, runs[i].conditions.pgv), trajectories[i].chi);
      s.order = runs[i].conditions.pgv;
      chart.series.push_back(std::move(s));
    }
  io::plot_xy(path, chart);
}

// Half-life against PGV (log-log) for the H.L. runs that have one, with the paper's
// t_half = 0.02 m / PGV and, given a calibration, its law over the same PGVs.
void plot_half_lives(const std::string& path, const std::vector<RunAnalysis>& runs,
                     const std::optional<io::Calibration>& calibration) {
  io::XYChart chart;
  chart.title = "half-life against peak ground velocity (H.L. runs)";
  chart.x_label = "PGV (m/s)";
  chart.y_label = "t_half (s)";
  chart.log_x = chart.log_y = true;
  io::XYSeries measured = io::make_series("measured (automated half-life)", {}, {}, io::SeriesStyle::points);
  for (const auto& a : runs)
    if (counts_as_hl(a) && a.half_life.ok())
      measured.x.push_back(a.conditions.pgv), measured.y.push_back(a.half_life.t_half);
  if (measured.x.empty()) throw ConfigError("", "--half-life-chart", "has no H.L. run with a half-life to draw");
  const auto [lo, hi] = std::minmax_element(measured.x.begin(), measured.x.end());
  const double v0 = *lo / 1.5, v1 = *hi * 1.5;
  auto law_series = [&](const std::string& title, const physics::DragLaw& d, bool dashed) {
    io::XYSeries line = io::make_series(title, {}, {});
    line.dashed = dashed;
    for (int k = 0; k <= 40; ++k) {
      const double v = v0 * std::pow(v1 / v0, k / 40.0);
      line.x.push_back(v);
      line.y.push_back(physics::half_life(d, v));
    }
    return line;
  };
  chart.series.push_back(measured);
  chart.series.push_back(law_series("paper: t_half = 0.02 m / PGV", physics::DragLaw{}, true));
  if (calibration)
    chart.series.push_back(law_series(
        "fitted: C = " + fmt(calibration->drag.constant, 3) + " m, n = " + fmt(calibration->drag.pgv_exponent, 3),
        calibration->drag, false));
  io::plot_xy(path, chart);
}

}  // namespace

void setup_analyze(CLI::App& app, AnalyzeOptions& o) {
  auto* cmd = app.add_subcommand("analyze", "regime, half-life, t_half * PGV and sinking law of measured runs (CSV)");
  cmd->add_option("paths", o.paths, "trajectory CSVs, or directories: every *.csv in them but index.csv")->required();
  cmd->add_flag("--json", o.json, "print one JSON object {runs, summary} instead of the table");
  cmd->add_flag("--experiment", o.experiment, "experiments: rigid below a 10 % drop of chi (simulations: 5 %)");
  cmd->add_flag("--h-inf-from-final", o.h_inf_from_final,
                "centre the half-life's 15 h_inf values on the run's final depth, not the isostatic one");
  cmd->add_option("--out", o.out_csv, "write the table as CSV");
  cmd->add_option("--master-curve", o.master_png, "write a PNG of chi against t * PGV for the H.L. runs");
  cmd->add_option("--half-life-chart", o.half_life_png, "write a PNG of t_half against PGV for the H.L. runs");
  cmd->add_option("--calibration", o.calibration,
                  "a calibration (liquefy fit --out) whose law the half-life chart draws");
  cmd->add_flag(
      "--allow-unrested", o.allow_unrested,
      "analyse runs whose intruder was not at rest when shaking began (rest: rested = false); refused otherwise");
}

int run_analyze(const AnalyzeOptions& o, std::ostream& out) {
  const auto paths = expand_run_paths(o.paths, {o.out_csv, o.master_png, o.half_life_png});
  {
    auto problems = outputs_among_inputs(
        paths, {{"--out", o.out_csv}, {"--master-curve", o.master_png}, {"--half-life-chart", o.half_life_png}});
    if (!problems.empty()) throw ConfigError(std::move(problems));
  }
  for (const auto* p : {&o.out_csv, &o.master_png, &o.half_life_png})
    if (!p->empty()) io::check_writable(*p);
  std::optional<io::Calibration> calibration;
  if (!o.calibration.empty()) calibration = io::read_calibration(o.calibration);
  analysis::AnalysisOptions options;
  if (o.experiment) options.criteria = analysis::regime_criteria(analysis::DataKind::experiment);
  options.h_inf_from_final = o.h_inf_from_final;

  auto analyzed = io::analyze_run_files(paths, options, o.allow_unrested);
  const auto& runs = analyzed.runs;
  const auto& trajectories = analyzed.trajectories;
  const auto s = analysis::summarize_runs(runs, trajectories);
  std::vector<Ensemble> ensembles;
  const auto ensemble_of = group_ensembles(runs, trajectories, ensembles);
  if (!o.master_png.empty() && std::none_of(runs.begin(), runs.end(), counts_as_hl))
    throw ConfigError("", "--master-curve",
                      "has no H.L. run to draw among the " + std::to_string(runs.size()) + " runs");

  if (!o.out_csv.empty())
    io::write_atomically(o.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " analyze: one row per run; rigid below a "
         << fmt(100 * options.criteria.chi_drop, 3) << " % drop of chi, G.E.L. above an acceleration s.d. of "
         << fmt(options.criteria.accel_sd, 3) << " m/s^2\n"
         << "# units: gamma = PGA/g (1), f_Hz (Hz), pgv_m_s (m/s), chi (1), accel_sd_m_s2 (m/s^2), t_half_s (s), "
            "t_half_pgv_m (m), h_inf_m (m), window_*_s (s); empty: does not exist for the run\n"
         << "# ensemble columns: over the runs of the row's grid point (same scene, shaking, bed size, medium and dt; any "
            "seed) when they have >= 2 seeds, else empty: median and percentile-bootstrap 95 % interval ("
         << analysis::default_resamples << " resamples of the median, RNG seed " << analysis::default_bootstrap_seed
         << ") over the seeds that have the figure; t_50_s time to half the final settlement (s); h_final_over_iso "
            "final depth over isostasy (1); share_* fraction of the point's runs in each regime (1)\n"
         << csv_columns;
      for (std::size_t i = 0; i < runs.size(); ++i)
        write_csv_row(os, runs[i], trajectories[i], ensemble_of[i] ? &ensembles[*ensemble_of[i]] : nullptr);
    });
  if (!o.master_png.empty()) plot_master_curve(o.master_png, runs, trajectories);
  if (!o.half_life_png.empty()) plot_half_lives(o.half_life_png, runs, calibration);

  const auto& sp = s.t_half_pgv;
  if (o.json) {
    std::string array = "[";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      auto run = json_of(runs[i]);
      if (const auto& m = trajectories[i].header.motion)
        run.add("motion_file", m->file).add("motion_factor", m->factor);
      array += (i ? ", " : "") + run.str();
    }
    const auto when = [&](double x) { return sp.count ? std::optional(x) : std::nullopt; };
    io::JsonObject j;
    j.add("runs", static_cast<long>(runs.size()))
        .add("rigid", s.rigid)
        .add("hl", s.hl)
        .add("gel", s.gel)
        .add("dry", s.dry)
        .add("too_short", s.too_short)
        .add("chi_drop_threshold", options.criteria.chi_drop)
        .add("t_half_pgv_count", sp.count)
        .add("t_half_pgv_median_m", when(sp.median))
        .add("t_half_pgv_q1_m", when(sp.q1))
        .add("t_half_pgv_q3_m", when(sp.q3))
        .add("t_half_pgv_min_m", when(sp.min))
        .add("t_half_pgv_max_m", when(sp.max))
        .add("t_50_pgv_exponent", s.has_t_50_pgv() ? std::optional(s.t_50_pgv.exponent) : std::nullopt)
        .add("t_50_pgv_exponent_ci_lo", s.has_t_50_pgv() ? std::optional(s.t_50_pgv.ci.lo) : std::nullopt)
        .add("t_50_pgv_exponent_ci_hi", s.has_t_50_pgv() ? std::optional(s.t_50_pgv.ci.hi) : std::nullopt)
        .add("t_50_pgv_points", s.t_50_pgv.groups)
        .add("t_50_pgv_runs", s.t_50_pgv.samples);
    out << "{\"runs\": " << array << "], \"summary\": " << j.str() << "}\n";
    return 0;
  }

  std::size_t file_w = 4;
  for (const auto& a : runs) file_w = std::max(file_w, a.source.size());
  // Wide enough for "too_short" only when a run is (the table of runs with a regime keeps its layout).
  const int regime_w = s.too_short ? 11 : 7;
  std::ostringstream t;
  t << std::left << std::setw(static_cast<int>(file_w) + 2) << "file" << std::setw(5) << "sat" << std::right
    << std::setw(9) << "Gamma" << std::setw(8) << "f_Hz" << std::setw(10) << "PGV_m_s" << std::setw(regime_w)
    << "regime" << std::setw(10) << "chi_final" << std::setw(14) << "accel_sd_m_s2" << std::setw(9) << "t_half_s"
    << std::setw(14) << "t_half*PGV_m" << std::setw(5) << "law" << std::setw(9) << "r"
    << "  half_life\n";
  for (const auto& a : runs) {
    const auto& c = a.conditions;
    t << std::left << std::setw(static_cast<int>(file_w) + 2) << a.source << std::setw(5)
      << (c.saturated ? "yes" : "dry") << std::right << std::setw(9) << fmt(c.gamma, 4) << std::setw(8)
      << fmt(c.frequency, 4) << std::setw(10) << fmt(c.pgv, 4) << std::setw(regime_w) << regime_of(a) << std::setw(10)
      << fmt(a.chi_final, 4) << std::setw(14) << fmt(a.cls.accel_sd, 3) << std::setw(9) << opt(t_half(a))
      << std::setw(14) << opt(a.t_half_pgv) << std::setw(5) << analysis::sinking_law_names.name(a.law) << std::setw(9)
      << opt(r_of(a), 5) << "  " << analysis::half_life_status_names.name(a.half_life.status) << "\n";
  }
  out << t.str() << "\n"
      << "runs         " << runs.size() << ": rigid " << s.rigid << ", hl " << s.hl << ", gel " << s.gel
      << (s.too_short ? ", too_short " + std::to_string(s.too_short) + " (shorter than one shaking period: no regime)"
                      : std::string())
      << " (dry " << s.dry << "); rigid below a " << fmt(100 * options.criteria.chi_drop, 3) << " % drop of chi\n";
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (const auto& m = trajectories[i].header.motion)
      out << "record       " << runs[i].source << ": the walls followed " << m->file << " (x " << fmt(m->factor, 4)
          << ", window " << m->window << "; Arias " << fmt(m->arias, 4) << " m/s, D5-95 " << fmt(m->d5_95, 4)
          << " s): Gamma and PGV above are the peaks the walls reached, f_Hz its equivalent sine's\n";
  if (const auto old =
          std::count_if(runs.begin(), runs.end(), [](const RunAnalysis& a) { return !a.cls.accel_from_run; }))
    out << "accel_sd     " << old << " of " << runs.size()
        << " run(s) have no '# accel:' header line (written before the in-run statistic): their s.d. is estimated "
           "from the CSV rows' ay, from accel_window_s on, and depends on the output interval\n";
  if (sp.count)
    out << "t_half*PGV   over " << sp.count << " H.L. run(s) with a half-life: median " << fmt(sp.median, 4)
        << " m, IQR " << fmt(sp.q1, 4) << " .. " << fmt(sp.q3, 4) << " m, range " << fmt(sp.min, 4) << " .. "
        << fmt(sp.max, 4) << " m (paper: C = 0.02 m)\n";
  else
    out << "t_half*PGV   no H.L. run with a half-life\n";
  if (const auto& b = s.t_50_pgv; s.has_t_50_pgv())
    out << "t_50 ~ PGV^b over " << b.samples << " H.L. run(s) at " << b.groups
        << " grid points: b = " << fmt(b.exponent, 3)
        << (std::isfinite(b.ci.lo) ? " [95 % CI " + fmt(b.ci.lo, 3) + ", " + fmt(b.ci.hi, 3) + "]"
                                   : std::string(" (no interval: fewer than two points have two seeds or more)"))
        << " (least squares on ln t_50, ln PGV; seeds resampled within their point); the drag law's t ~ C / PGV "
           "is b = -1\n";
  for (const auto& e : ensembles) {
    const auto& c = runs[e.members.front()].conditions;
    auto stat = [](const Stat& st, int digits) {
      return st.count ? fmt(st.median, digits) + " [" + fmt(st.ci.lo, digits) + ", " + fmt(st.ci.hi, digits) + "] (" +
                            std::to_string(st.count) + ")"
                      : std::string("-");
    };
    out << "ensemble     " << (c.saturated ? "sat" : "dry") << " Gamma " << fmt(c.gamma, 4) << " f "
        << fmt(c.frequency, 4) << " Hz, " << e.seeds << " seeds: median [95 % CI] (seeds with it) t_half*PGV "
        << stat(e.t_half_pgv, 4) << " m, t_50 " << stat(e.t_50, 4) << " s, h_final/h_iso " << stat(e.h_over_iso, 4)
        << "; rigid " << fmt(100 * e.share_rigid, 3) << " %, hl " << fmt(100 * e.share_hl, 3) << " %, gel "
        << fmt(100 * e.share_gel, 3) << " %\n";
    for (const auto& d : e.duplicates) out << "note         duplicate seed, counted once: " << d << "\n";
  }
  // A resampled median is one of the seeds' values (or the mean of two), so its percentile
  // interval lies within their range, which holds the true median with probability at most
  // 1 - 2 (1/2)^n: 75 % for 3 seeds, whatever the interval's nominal level.
  int fewest = 0;
  for (const auto& e : ensembles)
    if (e.seeds >= 2 && (fewest == 0 || e.seeds < fewest)) fewest = e.seeds;
  if (fewest >= 2 && fewest <= 4)
    out << "note         with n = " << fewest
        << " seeds a median's 95 % CI lies within the seeds' range, which holds the true median with probability at "
           "most 1 - 2^(1-n) = "
        << fmt(100.0 * (1.0 - std::pow(0.5, fewest - 1)), 3) << " % (more seeds lift that bound: 96.9 % at 6)\n";
  if (!o.out_csv.empty()) out << "wrote        " << o.out_csv << "\n";
  if (!o.master_png.empty()) out << "wrote        " << o.master_png << "\n";
  if (!o.half_life_png.empty()) out << "wrote        " << o.half_life_png << "\n";
  return 0;
}

}  // namespace liquefy::cli
