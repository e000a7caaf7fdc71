// `liquefy dem SCENE`: one run of the bundled 2D DEM, as the paper's simulations: pack (or
// reuse a cached bed), add water, drop the intruder, shake, record the intruder's trajectory.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "dem_job.hpp"
#include "liquefy/analysis/regime.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/dem_shaking.hpp"
#include "liquefy/io/output.hpp"
#include "progress.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

namespace {
std::vector<std::optional<double>> opt_list(const std::vector<double>& v) { return {v.begin(), v.end()}; }
// " 5 ms 0.9, 10 ms 0.73, ..." (m/s^2)
std::string by_window(const dem::AccelSummary& a) {
  std::string s;
  for (std::size_t k = 0; k < a.windows.size(); ++k)
    s += (k ? ", " : " ") + fmt(1000 * a.windows[k], 3) + " ms " + fmt(a.sds[k], 3);
  return s + " m/s^2";
}
// "shaking      A = ..., f = ..." for a sine; for a record, what drove the walls and its
// equivalent sine.
std::string shaking_line(const dem::ShakeSpec& shake, const dem::DemSummary& s,
                         const std::optional<analysis::RunMotion>& m) {
  const std::string peaks =
      "Gamma = " + fmt(s.gamma, 4) + ", PGV = " + fmt(s.pgv, 4) + " m/s, " + fmt(shake.duration, 4) + " s";
  if (!m)
    return "shaking      A = " + fmt(shake.amplitude, 4) + " m, f = " + fmt(shake.frequency, 4) + " Hz, " + peaks +
           "\n";
  std::string line = "shaking      record " + m->file + " (x " + fmt(m->factor, 4) + ", window " + m->window + ", " +
                     std::to_string(m->samples) + " samples at " + fmt(m->dt, 4) + " s, baseline-corrected): " + peaks +
                     "; Arias " + fmt(m->arias, 4) + " m/s, D5-95 " + fmt(m->d5_95, 4) +
                     " s; equivalent sine A = " + fmt(shake.amplitude, 4) + " m, f = " + fmt(shake.frequency, 4) +
                     " Hz\n";
  if (shake.record && shake.duration > shake.record->duration() * (1.0 + 1e-12))
    line += "note         the record ends at " + fmt(shake.record->duration(), 4) + " s: the walls rest from then to " +
            fmt(shake.duration, 4) + " s\n";
  return line;
}
}  // namespace

void setup_dem(CLI::App& app, DemCommandOptions& o) {
  auto* cmd = app.add_subcommand("dem", "run the bundled 2D DEM on a scene with a [dem] table");
  add_scene_args(*cmd, o.scene);
  add_motion_arg(*cmd, o.motion);
  cmd->add_option("--amplitude", o.amplitude, "shaking amplitude A (m); default [shaking] amplitude");
  cmd->add_option("--gamma", o.gamma, "shaking as Gamma = A w^2 / g (1), instead of --amplitude");
  cmd->add_option("--frequency", o.frequency, "shaking frequency (Hz); default [shaking] frequency");
  cmd->add_option("--duration", o.duration, "shaking duration (s); default [shaking] duration");
  cmd->add_option("--out", o.out_csv, "write the intruder's trajectory CSV");
  cmd->add_option("--plot", o.plot_png, "write a PNG of chi(t) and of the wall motion");
  cmd->add_option("--vtk", o.vtk_dir, "write ParaView frames (legacy VTK) into this directory");
  cmd->add_option("--vtk-every", o.vtk_every, "interval between VTK frames (s), default 0.05");
  cmd->add_option("--checkpoint", o.checkpoint, "checkpoint file: resumed if it exists, removed when the run ends");
  cmd->add_option("--checkpoint-every", o.checkpoint_every, "wall-clock seconds between checkpoints, default 60");
  cmd->add_option("--bed-cache", o.bed_cache,
                  "directory of cached packed beds (default $LIQUEFY_CACHE or ~/.cache/liquefy)");
  cmd->add_option("--threads", o.threads, "threads (default: 1 below 1000 grains, else all cores)");
  cmd->add_flag("--no-progress", o.no_progress, "no progress bar even on a terminal");
  cmd->add_flag("--allow-unrested", o.allow_unrested,
                "shake even if the intruder did not come to rest within dem.settle_time (else exit 3); the CSV then "
                "says rest: rested = false, which analyze, phase and fit refuse unless given the same flag");
}

int run_dem(const DemCommandOptions& o, std::ostream& out) {
  const auto loaded = load(o.scene, o.motion);
  if (!loaded.dem)
    throw ConfigError(loaded.source, "dem", "table is missing: the DEM needs [dem] (see models/paper_dem.toml)");
  const dem::DemScene& scene = *loaded.dem;

  // The shaking: flags override the scene's [shaking] table.
  std::vector<ConfigProblem> problems;
  const dem::ShakeSpec shake = io::dem_shaking(loaded, {o.amplitude, o.gamma, o.frequency, o.duration}, "--", problems);
  if (!(o.vtk_every > 0)) problems.push_back({"", "--vtk-every", "= " + fmt(o.vtk_every) + " violates vtk_every > 0"});
  if (o.threads < 0 || o.threads > 256)
    problems.push_back({"", "--threads", "= " + std::to_string(o.threads) + " violates 0 <= threads <= 256"});
  const auto clashes =
      output_clashes(o.scene.scene, {{"--out", o.out_csv}, {"--plot", o.plot_png}, {"--checkpoint", o.checkpoint}});
  problems.insert(problems.end(), clashes.begin(), clashes.end());
  if (!problems.empty()) throw ConfigError(std::move(problems));
  warn_if_oversubscribed("--threads", o.threads);
  for (const auto* p : {&o.out_csv, &o.plot_png})
    if (!p->empty()) io::check_writable(*p);
  if (!o.vtk_dir.empty()) fs::create_directories(o.vtk_dir);

  const int threads = o.threads > 0        ? o.threads
                      : scene.count < 1000 ? 1
                                           : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ProgressBar bar(!o.no_progress && !o.scene.json);
  std::cerr << "liquefy: dt = " << fmt(scene.dt(), 4) << " s"
            << (scene.time_step ? "" : " (default: min(sqrt(m/k)/10, half the stability limit))")
            << ", stability limit " << fmt(scene.stability(), 3) << " s, " << threads << " thread(s)\n";
  const JobProgress show = [&](const std::string& stage, double t, double total, double frac) {
    bar.show(stage, t, total, frac);
  };

  DemJob job{loaded.source,      &scene, shake, threads, o.out_csv, o.plot_png, o.vtk_dir, o.checkpoint, o.vtk_every,
             o.checkpoint_every, {}};
  job.allow_unrested = o.allow_unrested;
  if (loaded.record) job.motion = io::run_motion(*loaded.record);
  const auto res = run_dem_job(
      job, [&] { return cached_or_packed_bed(scene, o.bed_cache, threads, show); }, show);
  bar.done();
  if (res.failure)
    throw NumericalError("dem", "advance", "unstable", res.failure->t,
                         res.failure->str() + (o.out_csv.empty() ? "" : "; the trajectory so far is in " + o.out_csv));
  const auto& s = res.summary;
  const auto& cls = res.cls;
  const bool resumed = res.resumed;
  const double wall_s = res.wall_s, shake_wall0 = res.wall_s - res.shake_wall_s, shake_rate = res.shake_rate;

  const double ratio = s.h_final_over_iso.value_or(NAN);
  if (o.scene.json) {
    io::JsonObject j;
    j.add("scene", loaded.source)
        .add("regime", cls.label())
        .add("chi_final", s.chi_final)
        .add("chi_drop", cls.chi_drop)
        .add("h_final_over_iso", s.h_final_over_iso)
        .add("accel_sd", cls.accel_sd)
        .add("accel_sample_s", s.accel.sample_interval)
        .add("accel_window_s", s.accel.window)
        .add("accel_windows_s", opt_list(s.accel.windows))
        .add("accel_sd_by_window", opt_list(s.accel.sds))
        .add("porosity", s.porosity)
        .add("water_level", s.water_level)
        .add("h0", s.h0)
        .add("h_final", s.h_final)
        .add("h0_level", s.h0_level)
        .add("h_final_level", s.h_final_level)
        .add("h_iso", s.h_iso)
        .add("gamma", s.gamma)
        .add("pgv", s.pgv)
        .add("amplitude", shake.amplitude)
        .add("frequency", shake.frequency)
        .add("duration", shake.duration)
        .add("dt", s.dt)
        .add("particle_steps", s.particle_steps)
        .add("wall_s", wall_s)
        .add("shake_wall_s", wall_s - shake_wall0)
        .add("shake_particle_steps_per_s", shake_rate)
        .add("threads", static_cast<long>(threads))
        .add("resumed", resumed)
        .add("rested", s.rest.rested)
        .add("rest_intruder_ke_J", s.rest.intruder_ke)
        .add("rest_intruder_threshold_J", s.rest.intruder_threshold)
        .add("notes", s.notes);
    if (job.motion)
      j.add("motion_file", job.motion->file)
          .add("motion_fnv1a64", "0x" + hex16(job.motion->fnv1a64))
          .add("motion_factor", job.motion->factor)
          .add("motion_window", job.motion->window)
          .add("motion_arias_m_s", job.motion->arias)
          .add("motion_d5_95_s", job.motion->d5_95);
    out << j.str() << "\n";
    return 0;
  }
  out << "scene        " << loaded.source << " (seed " << scene.seed << ", " << scene.count << " grains)\n"
      << shaking_line(shake, s, job.motion) << "bed          porosity " << fmt(s.porosity, 4) << ", water level "
      << fmt(s.water_level, 5) << " m" << (scene.saturated ? "" : " (dry: reference surface only)") << "\n"
      << "intruder     h0 = " << fmt(s.h0, 4) << " m, h_final = " << fmt(s.h_final, 4)
      << " m, h_iso = " << (s.h_iso ? fmt(*s.h_iso, 4) + " m" : std::string("none"))
      << ", h(inf)/h_iso = " << (s.h_final_over_iso ? fmt(ratio, 3) : std::string("none"))
      << " (h below the bed surface beside it; below the water level: h0 = " << fmt(s.h0_level, 4)
      << " m, h_final = " << fmt(s.h_final_level, 4) << " m)\n"
      << "regime       " << cls.label()
      << (cls.too_short ? "  (shook " + fmt(shake.duration, 4) +
                              " s, less than one period 1/f = " + fmt(1.0 / shake.frequency, 4) +
                              " s: no regime can be told; give --duration >= " + fmt(1.0 / shake.frequency, 4) + ")"
                        : "  (chi drop " + fmt(100 * cls.chi_drop, 3) + " % vs 5 %, vertical acceleration s.d. " +
                              fmt(cls.accel_sd, 3) + " m/s^2 vs 0.6)")
      << "\n"
      << "accel s.d.   " << fmt(cls.accel_sd, 3) << " m/s^2: the velocity sampled every "
      << fmt(s.accel.sample_interval, 3) << " s, differenced over " << fmt(1000 * s.accel.window, 3)
      << " ms; by window:" << by_window(s.accel) << "\n"
      << "cost         " << fmt(wall_s, 3) << " s wall, " << s.particle_steps
      << " particle-steps (settling and shaking), "
      << "shaking at " << fmt(shake_rate, 3) << " particle-steps/s, dt = " << fmt(s.dt, 3) << " s"
      << (resumed ? " (resumed from checkpoint)" : "") << "\n";
  for (const auto& n : s.notes) out << "note         " << n << "\n";
  if (!o.out_csv.empty()) out << "wrote        " << o.out_csv << "\n";
  if (!o.plot_png.empty()) out << "wrote        " << o.plot_png << "\n";
  return 0;
}

}  // namespace liquefy::cli
