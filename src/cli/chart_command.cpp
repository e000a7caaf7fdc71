// `liquefy chart work-precision|stiffness SCENE`: every registered integrator on what `sink`
// solves for the scene (make_parameters, make_schedule, the model sink picks), timed, against
// a cvode-bdf reference at rtol 1e-12. Failures are statuses in the CSV and crosses in the
// chart, never numbers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ostream>
#include <sstream>

#include "commands.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

namespace liquefy::cli {

void setup_chart(CLI::App& app, ChartCommandOptions& opts) {
  auto* cmd = app.add_subcommand(
      "chart", "charts (CSV + PNG): work-precision, stiffness (integrators), dem-cost (DEM accuracy against cost)");
  cmd->add_option("kind", opts.kind, "work-precision | stiffness | dem-cost")->required();
  add_scene_args(*cmd, opts.scene);
  cmd->add_option("--out", opts.out_csv, "write the chart's CSV");
  cmd->add_option("--plot", opts.plot_png, "write the chart's PNG (needs gnuplot)");
  cmd->add_option("--repeats", opts.repeats, "timed solves per point, the median is reported (1..100, default 3)");
  auto& d = opts.dem_cost;
  auto dem_only = [&](const char* flag, auto& value, const char* help) {
    cmd->add_option(flag, value, std::string("dem-cost: ") + help);
  };
  dem_only("--dt", d.dt, "time steps (s): 5e-7,1e-6 | lo:hi:logN (default: 0.5, 1, 1.5 x the scene's)");
  dem_only("--grains", d.grains, "grain counts at the scene's width (default: 1/4, 1/2, 1 x the scene's)");
  dem_only("--width", d.width, "box widths (m), grains scaled to keep the bed depth (default: 1/2, 1 x)");
  dem_only("--gamma", d.gamma, "shaking Gamma = A w^2 / g (1, default 0.15: H.L.)");
  dem_only("--frequency", d.frequency, "shaking frequency (Hz, default [shaking] frequency)");
  dem_only("--duration", d.duration, "shaking duration (s, default [shaking] duration)");
  dem_only("--seeds", d.seeds,
           "realizations per point: beds packed from [dem] seed, seed + 1, ... (1..64, default 1); the chart "
           "reports their mean and the error's standard error");
  dem_only("--runs", d.runs_dir, "directory that keeps the runs (required; reused: finished runs are not rerun)");
  dem_only("--jobs", d.jobs, "runs side by side, one thread each (default: the machine's cores)");
  dem_only("--bed-cache", d.bed_cache, "directory of cached packed beds (default $LIQUEFY_CACHE or ~/.cache/liquefy)");
  cmd->add_flag("--no-progress", d.no_progress, "dem-cost: no progress bar even on a terminal");
}

namespace {

// Cost against accuracy or stiffness, both axes logarithmic, the key beside the plot.
io::XYChart log_log_chart(const std::string& title, const std::string& x_label) {
  io::XYChart c;
  c.title = title;
  c.x_label = x_label;
  c.y_label = "median wall time per trajectory (s)";
  c.key = io::KeyPlace::right;
  c.log_x = c.log_y = true;
  return c;
}

using namespace sinking;

struct Point {
  std::string integrator, setting, status;
  double rtol = 0, fixed_step = 0, error = NAN, time = NAN;  // 1, s, m, s
  long steps = 0, rhs = 0;
};

// Max |h - h_ref| (m) on the shared grid: the points both recorded, less each one's final
// point (the event time, which differs between methods).
double max_error(const IntegrationResult& r, const IntegrationResult& ref) {
  const std::size_t n = std::min(r.h.size(), ref.h.size());
  double e = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) e = std::max(e, std::abs(r.h[i] - ref.h[i]));
  return e;
}

// One setting: solved `repeats` times, the median wall time per trajectory.
Point solve(const IntegratorEntry& e, const IntegratorOptions& o, const SinkingProblem& pr, const Schedule& s,
            const IntegrationResult& ref, int repeats) {
  Point pt{std::string(e.name), "", "", o.rtol, o.fixed_step};
  auto integ = e.make(o);
  IntegrationResult r;
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    integ->integrate(pr, s, r);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (!is_success(r.status)) break;
  }
  std::sort(times.begin(), times.end());
  pt.steps = r.stats.steps;
  pt.rhs = r.stats.rhs_evals;
  if (!is_success(r.status)) {
    pt.status = r.message.find("unstable") != std::string::npos || r.message.find("diverged") != std::string::npos
                    ? "unstable"
                    : std::string(status_names.name(r.status));
    return pt;
  }
  pt.status = "ok";
  pt.time = times[times.size() / 2];
  pt.error = max_error(r, ref);
  return pt;
}

// The settings swept: rtol 1e-3 .. 1e-11 (adaptive), the output interval halved (fixed step),
// one solve (exact).
std::vector<IntegratorOptions> settings(const IntegratorEntry& e, const SinkOptions& base, const Schedule& s) {
  std::vector<IntegratorOptions> out;
  IntegratorOptions o = base.integrator_options;
  o.atol = 0.0;
  if (e.method == Method::closed_form || e.method == Method::exact_overdamped) return {o};
  if (e.method == Method::fixed_step) {
    const int halvings = e.name == "euler" ? 12 : 8;
    for (int j = 0; j <= halvings; ++j) o.fixed_step = s.output_interval / std::ldexp(1.0, j), out.push_back(o);
    return out;
  }
  for (int k = 3; k <= 11; ++k) o.rtol = std::pow(10.0, -k), out.push_back(o);
  return out;
}

std::string setting_text(const Point& p) {
  if (p.fixed_step > 0) return "fixed_step=" + fmt(p.fixed_step, 4);
  return "rtol=" + fmt(p.rtol, 3);
}

std::string csv_number(double x) { return std::isfinite(x) ? fmt(x, 10) : ""; }

struct Problem {
  io::LoadedScene loaded;
  SinkingParameters p;
  Model model = Model::inertial;
  Schedule s;
  double motion = 1.0;  // m, |h_eq - h0| (or the height sinking through): the error scale
};

Problem problem_of(const io::LoadedScene& loaded) {
  Problem pb{loaded, make_parameters(loaded.scene), Model::inertial, {}, 1.0};
  const auto report = run_sink(loaded.scene, loaded.solver);
  if (!report.choice.model)
    throw ConfigError(loaded.source, "shaking", "gives no sinking to integrate: " + report.choice.reason);
  pb.model = *report.choice.model;
  pb.s = make_schedule(loaded.scene, pb.p, loaded.solver);
  pb.motion = pb.p.h_eq ? std::abs(*pb.p.h_eq - pb.s.h0) : physics::shape_height(pb.p.shape);
  return pb;
}

IntegrationResult reference(const SinkingProblem& pr, const Schedule& s) {
  auto r = SundialsIntegrator({1e-12, 0.0, 10000000}).integrate(pr, s);
  if (!is_success(r.status))
    throw NumericalError("cvode-bdf", "reference", std::string(status_names.name(r.status)), r.t_reached, r.message);
  return r;
}

int run_work_precision(const ChartCommandOptions& opts, std::ostream& out) {
  const Problem pb = problem_of(load(opts.scene));
  const SinkingProblem pr{pb.model, pb.p};
  const auto ref = reference(pr, pb.s);
  std::string cross_check;
  if (pb.model == Model::overdamped && ExactOverdampedIntegrator({}).supports(pr, pb.s, nullptr)) {
    const auto ex = ExactOverdampedIntegrator({}).integrate(pr, pb.s);
    cross_check =
        "reference cross-check: max |cvode-bdf(1e-12) - exact-overdamped| = " + fmt(max_error(ex, ref), 3) + " m";
  }
  std::vector<Point> points;
  for (const auto& e : integrator_registry()) {
    if (!e.make({})->supports(pr, pb.s, nullptr)) continue;
    for (const auto& o : settings(e, pb.loaded.solver, pb.s))
      points.push_back(solve(e, o, pr, pb.s, ref, opts.repeats));
  }
  const std::string title = pb.loaded.source + ": work-precision, " + std::string(model_names.name(pb.model)) +
                            " model, reference cvode-bdf rtol 1e-12";
  if (!opts.plot_png.empty()) {
    io::XYChart chart = log_log_chart(title + (cross_check.empty() ? "" : "\n" + cross_check), "max error in h (m)");
    // Each method keeps its registry look (colour, dash, marker), in this chart and the stiffness one.
    int look = 0;
    for (const auto& e : integrator_registry()) {
      io::XYSeries ok = io::make_series(std::string(e.name), {}, {}, io::SeriesStyle::linespoints, look++);
      for (const auto& p : points)
        if (p.integrator == e.name && p.status == "ok")
          ok.x.push_back(std::max(p.error, 1e-16)), ok.y.push_back(p.time);
      if (!ok.x.empty()) chart.series.push_back(ok);
    }
    io::plot_xy(opts.plot_png, chart);
  }
  if (!opts.out_csv.empty())
    io::write_atomically(opts.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " chart work-precision\n# " << title << "\n";
      if (!cross_check.empty()) os << "# " << cross_check << "\n";
      os << "# units: rtol (1), fixed_step_s (s), max_error_m max |h - h_ref| on the shared output grid (m), "
            "time_s median wall time per trajectory over "
         << opts.repeats << " solves (s); empty where status is not ok\n";
      os << "integrator,setting,rtol,fixed_step_s,max_error_m,time_s,steps,rhs_evals,status\n";
      for (const auto& p : points)
        os << p.integrator << ',' << setting_text(p) << ',' << csv_number(p.fixed_step > 0 ? NAN : p.rtol) << ','
           << csv_number(p.fixed_step > 0 ? p.fixed_step : NAN) << ',' << csv_number(p.error) << ','
           << csv_number(p.time) << ',' << p.steps << ',' << p.rhs << ',' << p.status << '\n';
    });
  out << "scene        " << pb.loaded.source << "\nmodel        " << model_names.name(pb.model) << "\n";
  if (!cross_check.empty()) out << "check        " << cross_check << "\n";
  // Per method, the cheapest solve at a max error within 1e-6 of the motion.
  for (const auto& e : integrator_registry()) {
    const Point* best = nullptr;
    for (const auto& p : points)
      if (p.integrator == e.name && p.status == "ok" && p.error <= 1e-6 * pb.motion && (!best || p.time < best->time))
        best = &p;
    if (best)
      out << "1e-6         " << e.name << ": " << fmt(best->time * 1e6, 4) << " us at " << setting_text(*best)
          << " (error " << fmt(best->error, 3) << " m, " << best->steps << " steps)\n";
  }
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) out << "wrote        " << *path << "\n";
  return 0;
}

int run_stiffness(const ChartCommandOptions& opts, std::ostream& out) {
  const auto base = load(opts.scene);
  const Problem pb0 = problem_of(base);
  struct Row {
    Point pt;
    double scale, alpha, ratio;
  };
  std::vector<Row> rows;
  for (double scale : {1.0, 1e1, 1e2, 1e3, 1e4, 1e5}) {
    // alpha scales with the drag constant (alpha ~ t_half ~ C): the scene sink would solve.
    auto loaded = base;
    loaded.scene.drag.constant *= scale;
    const auto p = make_parameters(loaded.scene);
    const auto s = make_schedule(loaded.scene, p, loaded.solver);
    const SinkingProblem pr{pb0.model, p};  // the model of the unscaled scene, kept
    const auto ref = reference(pr, s);
    const double target = 1e-6 * pb0.motion;  // m
    const double ratio = p.tau / (p.mass / p.alpha);
    for (const auto& e : integrator_registry()) {
      if (!e.make({})->supports(pr, s, nullptr)) continue;
      Point best{std::string(e.name), "", "not_reached"};
      std::string last_status = "not_reached";
      for (const auto& o : settings(e, loaded.solver, s)) {
        const Point pt = solve(e, o, pr, s, ref, opts.repeats);
        if (pt.status == "ok" && pt.error <= target) {
          best = pt;
          break;
        }
        if (pt.status != "ok") last_status = pt.status, best = pt;
      }
      if (best.status != "ok" && best.status != "not_reached") best.status = last_status;
      rows.push_back({best, scale, p.alpha, ratio});
    }
  }
  const std::string title = base.source + ": stiffness, cost to max error 1e-6 of the motion (" +
                            fmt(1e-6 * pb0.motion, 3) + " m), " + std::string(model_names.name(pb0.model)) +
                            " model, alpha scaled 1 .. 1e5";
  if (!opts.plot_png.empty()) {
    // Two panels: the cost of each method that reached the target, and below it, per method,
    // where it did not and why (one row per method, one marker shape per status), so every
    // method is named and each failure is its own. A method that never reached the target
    // stays in the cost panel's key.
    io::Figure figure;
    figure.title = title;
    figure.panel_height = 470;
    io::XYChart chart = log_log_chart("", "alpha / alpha_scene (1)");
    io::XYChart failures;
    failures.x_label = chart.x_label;
    failures.log_x = true;
    failures.key = io::KeyPlace::right;
    failures.title = "where the target was not reached, and why";
    failures.x_range = std::pair{0.3, 3e5};
    chart.x_range = failures.x_range;
    const std::vector<std::pair<std::string, int>> statuses{
        {"unstable", 2}, {"step_limit", 1}, {"failed", 3}, {"not_reached", 6}};
    std::vector<io::XYSeries> failed;
    for (const auto& [status, pt] : statuses) {
      failed.push_back(io::make_series(status, {}, {}, io::SeriesStyle::points, 6));
      failed.back().point_type = pt;
    }
    int look = 0;
    double row = 0;  // rows downward from the top: the registry's order, as in the key
    for (const auto& e : integrator_registry()) {
      io::XYSeries ok = io::make_series(std::string(e.name), {}, {}, io::SeriesStyle::linespoints, look);
      bool ran = false;
      --row;
      for (const auto& r : rows) {
        if (r.pt.integrator != e.name) continue;
        ran = true;
        if (r.pt.status == "ok") {
          ok.x.push_back(r.scale), ok.y.push_back(r.pt.time);
          continue;
        }
        for (std::size_t k = 0; k < statuses.size(); ++k)
          if (statuses[k].first == r.pt.status || k + 1 == statuses.size()) {
            failed[k].x.push_back(r.scale), failed[k].y.push_back(row);
            break;
          }
      }
      ++look;
      if (!ran) {
        ++row;
        continue;
      }
      if (ok.x.empty()) ok.title += " (never reached)";
      chart.series.push_back(ok);
      failures.y_categories.push_back({row, std::string(e.name)});
    }
    for (auto& f : failed)
      if (!f.x.empty()) failures.series.push_back(std::move(f));
    figure.panels.push_back(std::move(chart));
    if (!failures.series.empty()) figure.panels.push_back(std::move(failures));
    io::plot_figure(opts.plot_png, figure);
  }
  if (!opts.out_csv.empty())
    io::write_atomically(opts.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " chart stiffness\n# " << title << "\n";
      os << "# units: alpha_scale (1), alpha_kg_s (kg/s), stiffness_ratio tau / (m / alpha) (1), rtol (1), "
            "fixed_step_s (s), max_error_m (m), time_s median wall time per trajectory (s); empty where status is not ok\n";
      os << "integrator,alpha_scale,alpha_kg_s,stiffness_ratio,setting,rtol,fixed_step_s,max_error_m,time_s,steps,rhs_evals,status\n";
      for (const auto& r : rows) {
        const auto& p = r.pt;
        os << p.integrator << ',' << fmt(r.scale, 3) << ',' << fmt(r.alpha, 10) << ',' << fmt(r.ratio, 6) << ','
           << (p.status == "ok" ? setting_text(p) : "") << ','
           << csv_number(p.status == "ok" && !(p.fixed_step > 0) ? p.rtol : NAN) << ','
           << csv_number(p.status == "ok" && p.fixed_step > 0 ? p.fixed_step : NAN) << ',' << csv_number(p.error) << ','
           << csv_number(p.time) << ',' << p.steps << ',' << p.rhs << ',' << p.status << '\n';
      }
    });
  out << "scene        " << base.source << "\nmodel        " << model_names.name(pb0.model) << "\n";
  for (const auto& r : rows)
    out << "alpha x " << fmt(r.scale, 3) << "  " << r.pt.integrator << ": "
        << (r.pt.status == "ok" ? fmt(r.pt.time * 1e6, 4) + " us at " + setting_text(r.pt) : r.pt.status) << "\n";
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) out << "wrote        " << *path << "\n";
  return 0;
}

}  // namespace

int run_chart(const ChartCommandOptions& opts, std::ostream& out) {
  std::vector<ConfigProblem> problems;
  if (opts.kind != "work-precision" && opts.kind != "stiffness" && opts.kind != "dem-cost")
    problems.push_back(
        {"", "kind", "= '" + opts.kind + "' is not a chart: one of work-precision | stiffness | dem-cost"});
  if (opts.kind != "dem-cost")
    for (const auto& flag : opts.dem_cost.given_flags())
      problems.push_back({"", flag, "is a dem-cost option: not used by the " + opts.kind + " chart"});
  if (opts.repeats < 1 || opts.repeats > 100)
    problems.push_back({"", "--repeats", "= " + std::to_string(opts.repeats) + " violates 1 <= repeats <= 100"});
  const auto clashes = output_clashes(opts.scene.scene, {{"--out", opts.out_csv}, {"--plot", opts.plot_png}});
  problems.insert(problems.end(), clashes.begin(), clashes.end());
  if (!problems.empty()) throw ConfigError(std::move(problems));
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) io::check_writable(*path);
  if (opts.kind == "dem-cost") return run_dem_cost(opts, out);
  return opts.kind == "work-precision" ? run_work_precision(opts, out) : run_stiffness(opts, out);
}

}  // namespace liquefy::cli
