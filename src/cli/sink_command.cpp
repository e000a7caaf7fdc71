// `liquefy sink SCENE`: the intruder's sinking under the scene's shaking.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <ostream>

#include "commands.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/motion/record_law.hpp"

namespace liquefy::cli {

void setup_sink(CLI::App& app, SinkCommandOptions& opts) {
  auto* cmd = app.add_subcommand("sink", "sinking of the intruder: regime, h_eq, t_half, final depth, settlement");
  add_scene_args(*cmd, opts.scene);
  cmd->add_option("--out", opts.out_csv, "write the trajectory CSV (t_s,h_m,v_m_s,chi)");
  cmd->add_option("--plot", opts.plot_png, "write a PNG chart of chi(t) and h(t) (needs gnuplot)");
  cmd->add_option("--model", opts.model, "inertial | overdamped | linear | auto (default: the scene's, else auto)");
  cmd->add_option("--integrator", opts.integrator, "integrator name, see --list-integrators (default auto)");
  cmd->add_option("--calibration", opts.calibration,
                  "a calibration file (liquefy fit --out) whose [drag] replaces the scene's");
  cmd->add_option(
      "--tolerance", opts.tolerance,
      "accuracy of --model auto: max_t |h - h_inertial| / |h0 - h_eq|, in [1e-8, 1) (default: the scene's, else 2e-2)");
  cmd->add_flag("--explain", opts.explain, "print every rung --model auto weighed, its error bound and verdict");
  cmd->add_flag("--list-integrators", opts.list_integrators, "list the registered integrators and exit");
  cmd->add_option("--batch", opts.batch,
                  "a CSV of sites: one scene per row, each column overriding a scene key (--out: results CSV)");
  cmd->add_option("--threads", opts.threads, "threads for --batch (default: all cores)");
  cmd->add_option(
      "--id-column", opts.id_column,
      "--batch: a column of the sites that must be there, copied to each result row (as every column that names no scene table is)");
  cmd->add_flag("--no-progress", opts.no_progress, "no progress bar for --batch");
  add_motion_arg(*cmd, opts.motion);
  cmd->add_option("--record-law", opts.record_law,
                  "how a record drives the drag: " + motion::record_law_choices() + " (default " +
                      std::string(motion::default_record_law) + "; equations: motion/record_law.hpp, README)");
}

namespace {

// The record law a run under a record uses: --record-law, checked against the registry.
std::vector<ConfigProblem> record_law_problems(const SinkCommandOptions& opts) {
  if (opts.record_law.empty() || motion::find_record_law(opts.record_law)) return {};
  return {
      {"", "--record-law", "= '" + opts.record_law + "' is not a record law: one of " + motion::record_law_choices()}};
}

physics::Mobility scene_mobility(const io::LoadedScene& loaded, const std::string& law_flag) {
  const auto& s = loaded.scene;
  const auto th = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const std::string law = law_flag.empty() ? std::string(motion::default_record_law) : law_flag;
  auto mob = motion::record_mobility(law, loaded.record->prepared.motion, {th.gamma_hl, s.drag});
  mob.source = loaded.record->path;
  return mob;
}

}  // namespace

namespace {

std::string json_report(const sinking::SinkReport& r, const std::string& scene) {
  const auto& res = r.result;
  io::JsonObject j;
  j.add("scene", scene)
      .add("regime", std::string(physics::regime_names.name(r.regime)))
      .add("gamma", r.gamma)
      .add("pga", r.pga)
      .add("pgv", r.pgv)
      .add("rho_eff", r.thresholds.rho_eff)
      .add("gamma_hl", r.thresholds.gamma_hl)
      .add("gamma_gel_immersed", r.thresholds.gamma_gel_immersed)
      .add("h0", r.h0)
      .add("h_eq", r.h_eq)
      .add("t_half", r.t_half)
      .add("h_final", r.h_final)
      .add("settlement", r.settlement)
      .add("t_end", r.t_end)
      .add("h_max", r.h_max)
      .add("t_h_max", r.t_h_max)
      .add("height", r.height)
      .add("drag_constant", r.drag_constant)
      .add("drag_constant_se", r.drag_constant_se)
      .add("drag_constant_lo",
           r.drag_constant_interval ? std::optional(r.drag_constant_interval->first) : std::optional<double>{})
      .add("drag_constant_hi",
           r.drag_constant_interval ? std::optional(r.drag_constant_interval->second) : std::optional<double>{})
      .add("drag_constant_source", r.drag_source)
      .add("drag_constant_origin", r.drag_origin)
      .add("settlement_low", r.settlement_low)
      .add("settlement_high", r.settlement_high)
      .add("model", std::string(r.choice.model ? sinking::model_names.name(*r.choice.model) : "none"))
      .add("integrator", r.choice.integrator)
      .add("reason", r.choice.reason)
      .add("sinks_through", r.sinks_through)
      .add("status", std::string(sinking::status_names.name(res.status)))
      .add("stop_reason", r.stop_reason)
      .add("t_settled", res.t_settled)
      .add("t_full_immersion", res.t_full_immersion)
      .add("t_bottom", res.t_bottom)
      .add("drag_t_half", r.drag_t_half)
      .add("alpha", r.alpha)
      .add("beta", r.beta)
      .add("inertial_time", r.inertial_time)
      .add("steps", res.stats.steps)
      .add("rhs_evals", res.stats.rhs_evals)
      .add("jac_evals", res.stats.jac_evals)
      .add("notes", r.notes)
      .add("tolerance", r.choice.tolerance)
      .add("error_bound", r.choice.bound)
      .add("no_error_bound", r.choice.no_bound)
      .add("fixed_step", r.choice.fixed_step)
      .add("rung", std::string(r.choice.rung ? sinking::rung_names.name(*r.choice.rung) : "none"));
  if (r.record)
    j.add("record", r.record->source)
        .add("record_law", r.record->law)
        .add("record_duration", r.record->duration)
        .add("record_dt", r.record->dt)
        .add("fluid_time", r.record->fluid_time)
        .add("segments", r.record->segments)
        .add("mobility_min", r.record->mobility_min)
        .add("mobility_max", r.record->mobility_max);
  return j.str();
}

}  // namespace

int run_sink_command(const SinkCommandOptions& opts, std::ostream& out) {
  if (opts.list_integrators) {
    // Names padded to the longest one, plus two spaces.
    std::size_t width = 0;
    for (const auto& e : sinking::integrator_registry()) width = std::max(width, e.name.size());
    for (const auto& e : sinking::integrator_registry())
      out << e.name << std::string(width + 2 - e.name.size(), ' ') << e.description << "\n";
    return 0;
  }
  if (!opts.batch.empty()) return run_sink_batch(opts, out);
  // Flags override the scene's [solver] table and are checked against the same registries;
  // their problems are reported together with the scene's.
  std::vector<ConfigProblem> problems;
  if (!opts.model.empty() && opts.model != "auto" && !sinking::model_names.parse(opts.model))
    problems.push_back(
        {"", "--model", "= '" + opts.model + "' is not a model: one of auto | " + sinking::model_names.choices()});
  if (!opts.integrator.empty() && opts.integrator != "auto" && !sinking::find_integrator(opts.integrator))
    problems.push_back(
        {"", "--integrator",
         "= '" + opts.integrator + "' is not an integrator: one of auto | " + sinking::integrator_choices()});
  if (!opts.id_column.empty())
    problems.push_back({"", "--id-column", "applies to --batch only: it names a column of the sites CSV"});
  for (auto& p : record_law_problems(opts)) problems.push_back(std::move(p));
  // An output that is an input, or both outputs one file: refused before anything is written.
  const auto clashes = output_clashes(opts.scene.scene, {{"--out", opts.out_csv}, {"--plot", opts.plot_png}});
  problems.insert(problems.end(), clashes.begin(), clashes.end());
  io::LoadedScene loaded = load_reporting(opts.scene, std::move(problems), opts.motion);
  auto& solver = loaded.solver;
  if (!opts.model.empty()) solver.model = opts.model, solver.model_origin = {"", "--model"};
  if (!opts.integrator.empty()) solver.integrator = opts.integrator, solver.integrator_origin = {"", "--integrator"};
  apply_tolerance_flag(solver, opts.tolerance);

  // A calibration's drag law replaces the scene's [drag] (the report says so).
  std::string calibration_note;
  std::optional<io::Calibration> calibration;
  if (!opts.calibration.empty()) {
    const auto& cal = calibration.emplace(io::read_calibration(opts.calibration));
    io::apply_calibration(loaded, cal);
    calibration_note = "drag from " + opts.calibration + " replaces the scene's [drag]: C = " + fmt(cal.drag.constant) +
                       " m, n = " + fmt(cal.drag.pgv_exponent) + ", pgv_reference = " + fmt(cal.drag.pgv_reference) +
                       " m/s";
    if (cal.final_depth_factor != 1.0)
      calibration_note += "; its final_depth_factor = " + fmt(cal.final_depth_factor) +
                          " is a property of the fit, not applied (sink sinks to isostasy)";
  }
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) io::check_writable(*path);
  if (!opts.record_law.empty() && !loaded.record)
    throw ConfigError("", "--record-law", "applies to a run under a record only (shaking.record or --motion FILE)");
  sinking::SinkReport report;
  try {
    report = loaded.record ? sinking::run_sink(loaded.scene, solver, scene_mobility(loaded, opts.record_law))
                           : sinking::run_sink(loaded.scene, solver);
  } catch (const ConfigError& e) {
    // The solver knows the scene, not its file: a problem of the scene without a place of
    // its own (no flag, no line) is the file's.
    auto ps = e.problems();
    for (auto& p : ps)
      if (p.where.empty() && p.key.rfind("--", 0) != 0) p.where = loaded.source;
    throw ConfigError(std::move(ps));
  }
  if (!calibration_note.empty()) report.notes.insert(report.notes.begin(), calibration_note);
  if (!loaded.implied_sine_note.empty()) report.notes.insert(report.notes.begin(), loaded.implied_sine_note);
  if (loaded.record && loaded.record->prepared.motion.t0 != 0.0)
    report.notes.push_back("t = 0 is the record's t = " + fmt(loaded.record->prepared.motion.t0) +
                           " s (its window's first sample)");
  set_drag_provenance(report, loaded);
  if (calibration) {
    if (auto note = io::calibration_weak_note(*calibration)) report.notes.push_back(*note);
    if (auto note = io::calibration_range_note(*calibration, report.pgv)) report.notes.push_back(*note);
  }
  if (!sinking::is_success(report.result.status))
    throw NumericalError(report.choice.integrator, "integrate",
                         std::string(sinking::status_names.name(report.result.status)), report.result.t_reached,
                         report.result.message);

  // The chart first: it is the output that can fail (gnuplot missing or failing). It is
  // written atomically, so a failed plot leaves nothing, and the CSV is written only then.
  if (!opts.plot_png.empty()) io::plot_trajectory(opts.plot_png, report, loaded.source + "\n" + report.brief());
  if (!opts.out_csv.empty()) {
    try {
      io::write_trajectory_csv(opts.out_csv, report, loaded.source);
    } catch (const IoError&) {
      std::error_code ec;
      if (!opts.plot_png.empty()) std::filesystem::remove(opts.plot_png, ec);  // all outputs or none
      throw;
    }
  }

  if (opts.scene.json) {
    std::string j = json_report(report, loaded.source);
    if (loaded.scene.medium.saturated)
      j.insert(j.size() - 1, ", \"scope\": " + io::json_quote(std::string(physics::drained_scope)));
    // The calibration file used, null without one.
    j.insert(j.size() - 1, ", \"calibration\": " +
                               (opts.calibration.empty() ? std::string("null") : io::json_quote(opts.calibration)));
    if (opts.explain) {
      std::vector<std::string> lines;
      for (const auto& v : report.choice.ladder)
        lines.push_back(std::string(sinking::rung_names.name(v.rung)) + ": " +
                        (v.accepted  ? "accepted"
                         : v.applies ? "rejected"
                                     : "n/a") +
                        ", E <= " + (v.bound ? fmt(*v.bound, 3) : std::string("-")) + ": " + v.why);
      io::JsonObject ladder;
      ladder.add("ladder", lines);
      const std::string l = ladder.str();  // {"ladder": [...]}
      j.insert(j.size() - 1, ", " + l.substr(1, l.size() - 2));
    }
    out << j << "\n";
  } else {
    out << "scene        " << loaded.source << "\n" << report.summary();
    if (loaded.scene.medium.saturated) out << "scope        " << physics::drained_scope << "\n";
    if (opts.explain) out << report.explanation();
    if (!opts.out_csv.empty()) out << "wrote        " << opts.out_csv << "\n";
    if (!opts.plot_png.empty()) out << "wrote        " << opts.plot_png << "\n";
  }
  return 0;
}

}  // namespace liquefy::cli
