// `liquefy fit PATH...`: calibrates the PGV drag law against reference runs (H.L. only) and
// writes the calibration file that `liquefy sink --calibration` reads.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <ostream>

#include "commands.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/fit/bootstrap.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/fit_request.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/reference_runs.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/run_paths.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "progress.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

void setup_fit(CLI::App& app, FitCommandOptions& o) {
  auto* cmd = app.add_subcommand("fit", "calibrate the drag law (C, optionally n and h_inf/h_iso) against H.L. runs");
  cmd->add_option("paths", o.paths, "trajectory CSVs, or directories (every *.csv except index.csv)")->required();
  cmd->add_option("--scene", o.scene, "scene TOML giving the intruder and grains (default: the runs' '# scene:')");
  cmd->add_option("--out", o.out_toml, "write the calibration (TOML), e.g. fits/dem/drag.toml");
  cmd->add_option("--plot", o.plot_png, "write a PNG of each run's chi(t) over the fitted model's (needs gnuplot)");
  cmd->add_option("--model", o.model, "sinking model fitted: inertial | overdamped | linear (default inertial)");
  cmd->add_option("--optimizer", o.optimizer,
                  "lm (default: Levenberg-Marquardt on exact sensitivities, GSL) | nlopt "
                  "(the --algorithm on the misfit alone)");
  cmd->add_option("--algorithm", o.algorithm,
                  "NLopt algorithm of --optimizer nlopt and of the comparison (default "
                  "LN_BOBYQA; global ones, e.g. GN_DIRECT_L, are polished by LN_BOBYQA): " +
                      fit::algorithm_choices());
  cmd->add_flag("--fit-exponent", o.fit_exponent, "also fit the PGV exponent n (needs runs at two PGVs or more)");
  cmd->add_flag("--fit-depth-factor", o.fit_depth_factor,
                "also fit the final-depth factor h_inf / h_iso, one for all runs");
  cmd->add_flag("--depth-factor-per-run", o.depth_factor_per_run,
                "fit one h_inf / h_iso per run (jointly with C; --factor and --factor-range apply to each), so that "
                "C measures only the time scale; exclusive with --fit-depth-factor");
  cmd->add_option("--initial", o.initial, "start from a calibration file's values");
  cmd->add_option("--constant", o.constant, "start value of C (m, default 0.02)");
  cmd->add_option("--exponent", o.exponent, "start value of n (1, default 1)");
  cmd->add_option("--factor", o.factor, "start value of h_inf / h_iso (1, default 1)");
  cmd->add_option("--constant-range", o.constant_range, "bounds of C: LO HI (m, default 1e-4 10)")->expected(2);
  cmd->add_option("--exponent-range", o.exponent_range, "bounds of n: LO HI (default 0.1 5)")->expected(2);
  cmd->add_option("--factor-range", o.factor_range, "bounds of h_inf / h_iso: LO HI (default 0.5 1.5)")->expected(2);
  cmd->add_option("--max-evaluations", o.max_evaluations,
                  "objective evaluations per fit (default 5000: a factor per run of ~15 runs needs ~2300)");
  cmd->add_option("--xtol", o.x_rel_tol, "relative parameter tolerance (default 1e-8)");
  cmd->add_option("--ftol", o.f_rel_tol, "relative objective tolerance (default 1e-12)");
  cmd->add_option("--half-life", o.half_lives,
                  "FILE=SECONDS: a run's measured half-life for the C cross-check "
                  "(default: the automated analysis')");
  cmd->add_flag("--no-leave-one-out", o.no_leave_one_out, "skip the leave-one-run-out refits");
  cmd->add_flag("--no-compare", o.no_compare, "skip the comparison of the three sinking models");
  cmd->add_flag(
      "--compare-from-start", o.compare_from_start,
      "the comparison's NLopt fits start from the start values, not the lm optimum (an independent search, slower)");
  cmd->add_option("--record-law", o.record_law,
                  "how a record-driven run's record drives the drag: " + motion::record_law_choices() + " (default " +
                      std::string(motion::default_record_law) +
                      "; the overdamped and linear models only; the comparison fits every law)");
  cmd->add_option("--threads", o.threads,
                  "threads evaluating the runs' models side by side (default 0: all cores; the result does not "
                  "depend on it)");
  cmd->add_flag("--json", o.json, "print one JSON object instead of the report");
  cmd->add_flag("--no-progress", o.no_progress, "no progress line on stderr (shown only on a terminal)");
  cmd->add_flag("--allow-unrested", o.allow_unrested,
                "fit runs whose intruder was not at rest when shaking began (rest: rested = false); refused otherwise");
  cmd->add_option("--bootstrap", o.bootstrap,
                  "N: refit on N resamples of the seeds within each grid point (sweep --seeds) for C's interval over "
                  "the DEM's chaos (20..100000; 200 is enough; each refit costs about one fit)");
}

namespace {

// The fit's options from the flags, through the one translation the Python module shares;
// problems are keyed by their flag (depth_factor_per_run -> --depth-factor-per-run).
fit::FitOptions fit_options(const FitCommandOptions& o, std::vector<ConfigProblem>& problems) {
  io::FitRequest q;
  q.model = o.model, q.optimizer = o.optimizer, q.algorithm = o.algorithm;
  if (!o.initial.empty()) q.initial = o.initial;
  q.fit_exponent = o.fit_exponent, q.fit_depth_factor = o.fit_depth_factor;
  q.depth_factor_per_run = o.depth_factor_per_run;
  q.constant = o.constant, q.exponent = o.exponent, q.factor = o.factor;
  auto range = [](const std::vector<double>& v) {
    return v.size() == 2 ? std::optional(std::pair{v[0], v[1]}) : std::nullopt;
  };
  q.constant_range = range(o.constant_range), q.exponent_range = range(o.exponent_range);
  q.factor_range = range(o.factor_range);
  q.max_evaluations = o.max_evaluations, q.x_rel_tol = o.x_rel_tol, q.f_rel_tol = o.f_rel_tol;
  q.leave_one_out = !o.no_leave_one_out;
  q.compare_from_start = o.compare_from_start;
  q.record_law = o.record_law;
  q.threads = o.threads;
  const auto flag = [](std::string_view field) {
    std::string k = "--" + std::string(field);
    std::replace(k.begin(), k.end(), '_', '-');
    return k;
  };
  return io::fit_options(q, flag, problems);
}

std::map<std::string, double> half_life_flags(const std::vector<std::string>& flags,
                                              std::vector<ConfigProblem>& problems) {
  std::map<std::string, double> out;
  for (const auto& f : flags) {
    const auto eq = f.rfind('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0.0 : std::strtod(f.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == f.c_str() + eq + 1 || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
      problems.push_back({"", "--half-life", "= '" + f + "' must be FILE=SECONDS with SECONDS > 0"});
    else
      out[fs::path(f.substr(0, eq)).lexically_normal().string()] = v;
  }
  return out;
}

}  // namespace

int run_fit(const FitCommandOptions& o, std::ostream& out) {
  std::vector<ConfigProblem> problems;
  const auto files = io::expand_fit_paths(o.paths);
  auto options = fit_options(o, problems);
  const auto half_lives = half_life_flags(o.half_lives, problems);
  fit::SeedBootstrapOptions bootstrap;
  bootstrap.resamples = o.bootstrap;
  if (o.bootstrap)
    for (auto& p : bootstrap.problems())
      if (p.key == "resamples") problems.push_back({"", "--bootstrap", std::move(p.message)});
  std::vector<std::pair<std::string, std::string>> outputs{{"--out", o.out_toml}, {"--plot", o.plot_png}};
  for (const auto& f : files) {
    for (const auto& c : output_clashes(f, outputs))
      problems.push_back(
          {c.where, c.key, c.message.substr(0, c.message.find(" is the scene file")) + " is a run file"});
  }
  for (const auto& c : output_clashes("", outputs)) problems.push_back(c);
  if (!problems.empty()) throw ConfigError(std::move(problems));
  for (const auto* p : {&o.out_toml, &o.plot_png})
    if (!p->empty()) io::check_writable(*p);

  io::ReferenceRunsOptions ro;
  ro.scene = o.scene;
  ro.half_lives = half_lives;
  ro.allow_unrested = o.allow_unrested;
  ro.half_life_about_final_depth = o.depth_factor_per_run;
  auto set = io::load_reference_runs(files, ro);
  const auto& runs = set.runs;
  const auto& hl_files = set.files;
  const auto& skipped = set.skipped;
  const auto& loaded = set.scene;

  // A progress line on a terminal: the stage, its evaluations and best misfit (rms per run).
  ProgressBar progress(!o.no_progress);
  if (progress.enabled()) {
    options.progress = [&progress](const fit::FitProgress& p) {
      progress.line("fit: " + p.stage + ", " + std::to_string(p.evaluations) + " evaluations, best rms misfit " +
                    fmt(p.rms(), 4) + ", wall " + fmt(progress.elapsed(), 3) + " s");
    };
  }
  const auto result = fit::fit_drag(runs, options);
  std::vector<fit::ModelScore> scores;
  if (!o.no_compare) scores = fit::compare_models(runs, options, &result);
  std::optional<fit::SeedBootstrap> boot;
  if (o.bootstrap) {
    if (progress.enabled())
      bootstrap.progress = [&progress](int done, int of) {
        progress.line("fit: bootstrap over seeds " + std::to_string(done) + "/" + std::to_string(of) + ", wall " +
                      fmt(progress.elapsed(), 3) + " s");
      };
    boot = fit::bootstrap_over_seeds(runs, options, result, bootstrap);
  }
  progress.done();

  // The chart first (the output that can fail), then the calibration: all outputs or none.
  // Small multiples: a panel per run, its data and the fitted model, one y range for all so
  // the panels compare (26 curves in one panel were unreadable).
  if (!o.plot_png.empty()) {
    io::Figure figure;
    figure.title = "liquefy fit: " + result.brief() + "\nsolid: the run's chi(t); dashed: the fitted " +
                   std::string(sinking::model_names.name(result.model)) + " model";
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& r : result.runs)
      for (const auto* v : {&r.chi, &r.chi_model})
        for (double x : *v)
          if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    const double pad = 0.05 * std::max(hi - lo, 1e-3);
    // Panels in order of PGV, the law's variable: the reader follows the fit across it.
    std::vector<const fit::RunFit*> order;
    for (const auto& r : result.runs) order.push_back(&r);
    std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) { return a->pgv < b->pgv; });
    for (const auto* run : order) {
      const auto& r = *run;
      io::XYChart c;
      c.title = fs::path(r.name).stem().string() + ": PGV " + fmt(r.pgv, 3) + " m/s" +
                (result.depth_factor_per_run ? ", h_inf/h_iso " + fmt(r.final_depth_factor, 3) : "");
      c.x_label = "t (s)";
      c.y_label = "chi (1)";
      c.key = io::KeyPlace::none;
      c.y_range = std::pair{lo - pad, hi + pad};
      c.series.push_back(io::make_series("run", r.t, r.chi, io::SeriesStyle::line, 0));
      auto model = io::make_series("fitted model", r.t, r.chi_model, io::SeriesStyle::line, 1);
      model.dashed = true;
      c.series.push_back(std::move(model));
      figure.panels.push_back(std::move(c));
    }
    const std::size_t n = figure.panels.size();
    figure.columns = n <= 1 ? 1 : n <= 4 ? 2 : n <= 9 ? 3 : 4;
    figure.panel_width = 420;
    figure.panel_height = 280;
    io::plot_figure(o.plot_png, figure);
  }
  if (!o.out_toml.empty()) {
    try {
      io::write_calibration(o.out_toml,
                            io::calibration_from_fit(result, hl_files, io::utc_now(), boot ? &*boot : nullptr));
    } catch (const Error&) {
      std::error_code ec;
      if (!o.plot_png.empty()) fs::remove(o.plot_png, ec);
      throw;
    }
  }

  if (o.json) {
    io::JsonObject j;
    auto se = [&](fit::Parameter p) {
      const auto* e = result.estimate(p);
      return e ? e->se : std::nullopt;
    };
    j.add("model", std::string(sinking::model_names.name(result.model)))
        .add("optimizer", std::string(fit::fit_method_names.name(result.method)))
        .add("algorithm", result.optimizer.algorithm)
        .add("status", std::string(fit::optimize_status_names.name(result.optimizer.status)))
        .add("quality", std::string(result.quality()))
        .add("weak_reasons", result.weak_reasons)
        .add("code", result.optimizer.code)
        .add("evaluations", static_cast<long>(result.optimizer.evaluations))
        .add("constant", result.drag.constant)
        .add("constant_se", se(fit::Parameter::constant))
        .add("pgv_exponent", result.drag.pgv_exponent)
        .add("pgv_exponent_se", se(fit::Parameter::pgv_exponent))
        .add("pgv_reference", result.drag.pgv_reference)
        .add("final_depth_factor", result.drag.final_depth_factor)
        .add("final_depth_factor_se", se(fit::Parameter::final_depth_factor))
        .add("depth_factor_per_run", result.depth_factor_per_run)
        .add("record_law", result.record_law)  // "" when no run was record-driven
        .add("record_runs", static_cast<long>(result.record_runs));
    if (result.depth_factor_per_run) {
      // In the order of "runs"; the top-level final_depth_factor is their median.
      std::vector<std::optional<double>> f, f_se;
      for (const auto& r : result.runs) f.emplace_back(r.final_depth_factor), f_se.push_back(r.final_depth_factor_se);
      j.add("run_final_depth_factor", f).add("run_final_depth_factor_se", f_se);
    }
    std::vector<std::optional<double>> run_rms;
    for (const auto& r : result.runs) run_rms.emplace_back(r.rms_misfit);
    j.add("run_rms_misfit", run_rms)
        .add("rms_misfit", result.rms_misfit)
        .add("rss", result.rss)
        .add("points", result.points)
        .add("aic", result.aic)
        .add("median_thalf_pgv", result.median_thalf_pgv)
        .add("thalf_pgv_count", static_cast<long>(result.thalf_pgv_count))
        .add("runs", hl_files)
        .add("skipped", skipped);
    if (boot)
      j.add("bootstrap_resamples", static_cast<long>(boot->resamples))
          .add("bootstrap_widening", boot->widening)
          .add("bootstrap_t_factor", boot->t_factor)
          .add("bootstrap_degrees_of_freedom", boot->degrees_of_freedom)
          .add("bootstrap_points_with_seeds", boot->points_with_seeds)
          .add("constant_bootstrap_median", boot->median)
          .add("constant_bootstrap_lo", boot->interval.lo)
          .add("constant_bootstrap_hi", boot->interval.hi);
    for (const auto& s : scores) {
      const std::string k = fit::score_key(s);
      if (s.error.empty())
        j.add("aic_" + k, s.aic)
            .add("rms_misfit_" + k, s.rms_misfit)
            .add("constant_" + k, s.constant)
            .add("evaluations_" + k, static_cast<long>(s.evaluations));
      else
        j.add("aic_" + k, std::optional<double>{});
    }
    j.add("notes", result.notes);
    out << j.str() << "\n";
    return 0;
  }
  out << "scene        " << loaded.source << "\n" << result.summary();
  if (!scores.empty()) out << fit::comparison_table(scores);
  if (boot) out << "bootstrap    " << boot->summary() << "\n";
  for (const auto& s : skipped) out << "skipped      " << s << "\n";
  if (!o.out_toml.empty()) out << "wrote        " << o.out_toml << "\n";
  if (!o.plot_png.empty()) out << "wrote        " << o.plot_png << "\n";
  return 0;
}

}  // namespace liquefy::cli
