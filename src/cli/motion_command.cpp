// `liquefy motion FILE`: a ground-motion record's intensity measures (PGA, PGV, PGD, Arias,
// D5-95, CAV, T_m, predominant frequency), optionally windowed and scaled, with --scene the
// time above and the exceedances of the scene's Gamma_HL g and Gamma_GEL_im g and the regime
// the peak implies. --out writes t, a, v, d of the baseline-corrected motion; --plot draws them.
#include <cmath>
#include <filesystem>
#include <ostream>

#include "commands.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/motion_reader.hpp"
#include "liquefy/io/motion_writer.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/motion/intensity.hpp"
#include "liquefy/motion/synthetic.hpp"
#include "liquefy/physics/thresholds.hpp"

namespace liquefy::cli {

void setup_motion(CLI::App& app, MotionCommandOptions& opts) {
  auto* cmd = app.add_subcommand("motion", "intensity measures of a ground-motion record (AT2, CSV, two-column)");
  cmd->add_option("file", opts.file, "the record: PEER .AT2, CSV (t_s + a_m_s2 | a_g | a_cm_s2) or two columns 't a'");
  cmd->add_option("--format", opts.format, "at2 | csv | two-column (default: detected from the content)");
  cmd->add_option("--dt", opts.dt, "s, the sample interval of a two-column file (else its '# dt =' line)");
  cmd->add_option("--units", opts.units, "g | m/s^2 | cm/s^2 | gal: a two-column file's units (default m/s^2)");
  cmd->add_flag("--no-resample", opts.no_resample, "refuse an uneven CSV time column instead of resampling it");
  cmd->add_option("--start", opts.start, "s, keep the record from this time (the record's own times)");
  cmd->add_option("--end", opts.end, "s, keep the record up to this time");
  cmd->add_option("--window", opts.window, "d5-95: keep the significant duration (5 % to 95 % of the Arias intensity)");
  cmd->add_option("--scale", opts.scale, "multiply every sample by this factor (after the window)");
  cmd->add_option("--target-pga", opts.target_pga, "g, scale the record to this PGA (after the window)");
  cmd->add_option("--scene", opts.scene, "a scene whose Gamma_HL and Gamma_GEL_im the record is measured against");
  cmd->add_option("--out", opts.out_csv, "CSV of t_s,a_m_s2,v_m_s,d_m (baseline-corrected)");
  cmd->add_option("--plot", opts.plot_png, "PNG of a, v and d against t (needs gnuplot)");
  cmd->add_flag("--json", opts.json, "print one JSON object instead of the report");
  auto* synth = cmd->add_subcommand(
      "synth", "write a synthetic record: Kanai-Tajimi filtered white noise under a Saragoni-Hart envelope (AT2)");
  synth->add_option("--pga", opts.synth_pga, "g, the PGA it is scaled to")->required();
  synth->add_option("--duration", opts.synth_duration, "s, its length (the envelope's T_w)")->required();
  synth->add_option("--seed", opts.synth_seed, "the noise generator's seed (the same seed, the same record)")
      ->required();
  synth->add_option("--f0", opts.synth_f0, "Hz, the Kanai-Tajimi ground frequency (default 2.5)");
  synth->add_option("--zeta", opts.synth_zeta, "the Kanai-Tajimi ground damping (default 0.6)");
  synth->add_option("--dt", opts.synth_dt, "s, the sample interval (default 0.005)");
  synth->add_option("--out", opts.synth_out, "the AT2 file to write")->required();
  synth->callback([&opts] { opts.synth = true; });
}

namespace {

int run_motion_synth(const MotionCommandOptions& opts, std::ostream& out) {
  motion::SynthOptions s;
  s.pga_g = *opts.synth_pga;
  s.duration = *opts.synth_duration;
  if (*opts.synth_seed < 0)
    throw ConfigError("", "--seed", "= " + std::to_string(*opts.synth_seed) + " violates seed >= 0");
  s.seed = static_cast<std::uint64_t>(*opts.synth_seed);
  if (opts.synth_f0) s.f0 = *opts.synth_f0;
  if (opts.synth_zeta) s.zeta = *opts.synth_zeta;
  if (opts.synth_dt) s.dt = *opts.synth_dt;
  io::check_writable(opts.synth_out);
  const auto made = motion::synthesize(s);
  io::write_at2(opts.synth_out, made.motion, made.header);
  const auto im = motion::intensity_measures(made.motion);
  out << "wrote         " << opts.synth_out << "  (" << made.motion.size() << " samples, dt = " << fmt(s.dt) << " s)\n"
      << "method        " << made.header[0] << "\n"
      << "parameters    " << made.header[1] << "\n"
      << "PGA           " << fmt(im.pga_g, 4) << " g, PGV " << fmt(im.pgv, 4) << " m/s, D5-95 "
      << fmt(im.d5_95.duration, 4) << " s, f_p " << fmt(im.predominant_frequency, 4)
      << " Hz (Kanai-Tajimi peak r_p f0 = " << fmt(motion::kanai_tajimi_peak(s.zeta) * s.f0, 4) << " Hz)\n";
  return 0;
}

}  // namespace

namespace {

bool same_path(const std::string& a, const std::string& b) {
  std::error_code ec;
  return !a.empty() && !b.empty() && std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec) &&
         std::filesystem::equivalent(a, b, ec);
}

// The flags' own problems, all at once.
std::vector<ConfigProblem> flag_problems(const MotionCommandOptions& o) {
  std::vector<ConfigProblem> p;
  if (!o.format.empty() && !io::motion_format_names.parse(o.format))
    p.push_back({"", "--format", "= '" + o.format + "' is not one of " + io::motion_format_names.choices()});
  if (!o.window.empty() && o.window != "d5-95")
    p.push_back({"", "--window", "= '" + o.window + "' is not one of d5-95"});
  if (!o.window.empty() && (o.start || o.end))
    p.push_back({"", "--window", "and --start/--end both cut the record: give one of them"});
  if (o.scale && o.target_pga) p.push_back({"", "--scale", "and --target-pga both scale the record: give one of them"});
  for (const auto& [flag, path] : {std::pair{"--out", o.out_csv}, std::pair{"--plot", o.plot_png}}) {
    if (same_path(path, o.file)) p.push_back({"", flag, "= '" + path + "' is the record: writing it would destroy it"});
    if (same_path(path, o.scene))
      p.push_back({"", flag, "= '" + path + "' is the scene file: writing it would destroy it"});
  }
  const auto clashes = output_clashes("", {{"--out", o.out_csv}, {"--plot", o.plot_png}});
  p.insert(p.end(), clashes.begin(), clashes.end());
  return p;
}

using Level = motion::LevelExposure;

}  // namespace

int run_motion(const MotionCommandOptions& opts, std::ostream& out) {
  if (opts.synth) return run_motion_synth(opts, out);
  if (opts.file.empty())
    throw ConfigError("", "file", "is missing: give a record (AT2, CSV, two-column), or use `motion synth`");
  if (auto problems = flag_problems(opts); !problems.empty()) throw ConfigError(std::move(problems));
  if (!opts.out_csv.empty()) io::check_writable(opts.out_csv);
  if (!opts.plot_png.empty()) io::check_writable(opts.plot_png);

  io::MotionReadOptions read;
  if (!opts.format.empty()) read.format = io::motion_format_names.parse(opts.format);
  read.dt = opts.dt;
  if (!opts.units.empty()) read.units = opts.units;
  read.resample = !opts.no_resample;
  const auto loaded = io::read_motion(opts.file, read);
  std::optional<io::LoadedScene> scene;
  if (!opts.scene.empty()) scene = load(SceneArgs{opts.scene, {}, false});

  // Window first, then scale (motion::prepare, shared with the scene's record keys).
  const auto prepared =
      motion::prepare(loaded.motion, {opts.start, opts.end, opts.window == "d5-95", opts.scale, opts.target_pga});
  const motion::GroundMotion& m = prepared.motion;
  const double factor = prepared.factor;
  const auto corrected = motion::baseline_correct(m);
  const auto im = motion::intensity_measures(m, corrected);

  std::optional<physics::Thresholds> th;
  std::vector<Level> levels;
  if (scene) {
    const auto& s = scene->scene;
    th = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
    levels = motion::threshold_exposure(m, *th);
  }
  const std::string& windowed = prepared.window;

  // The chart first: when gnuplot fails, no CSV is left behind either (as in sink).
  if (!opts.plot_png.empty()) {
    std::vector<double> t(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) t[i] = m.time(i);
    io::PlotPanel a{"a (m/s^2)", io::KeyPlace::below, {{"a (baseline-corrected)", corrected.motion.a}}};
    for (const auto& l : levels)
      for (double sign : {1.0, -1.0})
        a.curves.push_back({(sign > 0 ? "+" : "-") + std::string(l.name) +
                                " g = " + fmt(sign * l.gamma * standard_gravity, 4) + " m/s^2",
                            std::vector<double>(m.size(), sign * l.gamma * standard_gravity)});
    // One curve per panel needs no key: the axis names it.
    io::PlotPanel v{"v (m/s)", io::KeyPlace::none, {{"v", corrected.v}}};
    io::PlotPanel d{"d (m)", io::KeyPlace::none, {{"d", corrected.d}}};
    auto figure = io::panels_figure(loaded.source + ": PGA " + fmt(im.pga_g, 4) + " g, PGV " + fmt(im.pgv, 4) + " m/s",
                                    t, "t (s)", {a, v, d});
    // A level's + and - lines share its look.
    auto& levels_drawn = figure.panels[0].series;
    for (std::size_t k = 1; k < levels_drawn.size(); ++k) levels_drawn[k].look = 1 + static_cast<int>((k - 1) / 2);
    io::plot_figure(opts.plot_png, figure);
  }
  if (!opts.out_csv.empty()) io::write_motion_csv(opts.out_csv, corrected, loaded.source);

  if (opts.json) {
    io::JsonObject j;
    j.add("source", loaded.source)
        .add("format", std::string(io::motion_format_names.name(loaded.format)))
        .add("units", loaded.units)
        .add("samples", static_cast<long>(m.size()))
        .add("dt", m.dt)
        .add("t_start", m.time(0))
        .add("t_end", m.time(m.size() - 1))
        .add("window", windowed)
        .add("scale", factor)
        .add("resampled", loaded.resampled.value_or(""))
        .add("pga", im.pga)
        .add("pga_g", im.pga_g)
        .add("t_pga", im.t_pga)
        .add("pgv", im.pgv)
        .add("t_pgv", im.t_pgv)
        .add("pgd", im.pgd)
        .add("t_pgd", im.t_pgd)
        .add("baseline", "linear-velocity")
        .add("acceleration_offset", im.acceleration_offset)
        .add("initial_velocity", im.initial_velocity)
        .add("arias", im.arias)
        .add("t5", im.d5_95.t_start)
        .add("t95", im.d5_95.t_end)
        .add("d5_95", im.d5_95.duration)
        .add("cav", im.cav)
        .add("mean_period", im.mean_period)
        .add("predominant_frequency", im.predominant_frequency);
    if (scene) {
      const auto margin = physics::regime_margin(im.pga_g, *th);
      j.add("scene", scene->source).add("gamma_hl", th->gamma_hl).add("gamma_gel_immersed", th->gamma_gel_immersed);
      for (const auto& [key, l] : {std::pair{"hl", levels[0]}, std::pair{"gel", levels[1]}})
        j.add(std::string("time_above_") + key, l.e.time_above)
            .add(std::string("exceedances_") + key, l.e.exceedances)
            .add(std::string("cycles_") + key, l.e.cycles);
      j.add("gamma", im.pga_g)
          .add("regime", std::string(physics::regime_names.name(margin.regime)))
          .add("nearest_boundary", std::string(margin.nearest))
          .add("margin", margin.margin);
    }
    out << j.str() << "\n";
    return 0;
  }

  out << "record        " << loaded.source << "  (" << io::motion_format_names.name(loaded.format) << ", in "
      << loaded.units << "; " << m.size() << " samples, dt = " << fmt(m.dt) << " s, " << fmt(m.time(0)) << " to "
      << fmt(m.time(m.size() - 1)) << " s)\n";
  if (loaded.resampled) out << "resampled     " << *loaded.resampled << "\n";
  if (windowed == "d5-95")
    out << "window        d5-95 of the record as read\n";
  else if (windowed == "start-end")
    out << "window        " << fmt(m.time(0)) << " to " << fmt(m.time(m.size() - 1)) << " s\n";
  if (factor != 1.0)
    out << "scale         x " << fmt(factor) << (opts.target_pga ? " (to the target PGA)" : "") << "\n";
  out << "PGA           " << fmt(im.pga_g, 4) << " g = " << fmt(im.pga, 4) << " m/s^2  at t = " << fmt(im.t_pga, 4)
      << " s\n";
  out << "PGV           " << fmt(im.pgv, 4) << " m/s  at t = " << fmt(im.t_pgv, 4) << " s  (baseline-corrected)\n";
  out << "PGD           " << fmt(im.pgd, 4) << " m  at t = " << fmt(im.t_pgd, 4) << " s  (baseline-corrected)\n";
  out << "baseline      linear in velocity (least-squares line of v removed): a offset "
      << fmt(im.acceleration_offset, 3) << " m/s^2, v(t0) = " << fmt(im.initial_velocity, 3) << " m/s\n";
  out << "Arias         " << fmt(im.arias, 4) << " m/s  (pi / 2g int a^2 dt)\n";
  out << "D5-95         " << fmt(im.d5_95.duration, 4) << " s  (" << fmt(im.d5_95.t_start, 4) << " to "
      << fmt(im.d5_95.t_end, 4) << " s)\n";
  out << "CAV           " << fmt(im.cav, 4) << " m/s  (int |a| dt)\n";
  out << "T_m           " << (std::isfinite(im.mean_period) ? fmt(im.mean_period, 4) + " s" : std::string("undefined"))
      << "  (Rathje et al. 1998: Fourier amplitudes 0.25-20 Hz)\n";
  out << "f_p           "
      << (std::isfinite(im.predominant_frequency) ? fmt(im.predominant_frequency, 4) + " Hz" : std::string("undefined"))
      << "  (largest Fourier amplitude)\n";
  if (scene) {
    const auto margin = physics::regime_margin(im.pga_g, *th);
    out << "scene         " << scene->source << "\n";
    for (const auto& l : levels)
      out << "  " << l.name << std::string(14 - std::string(l.name).size(), ' ') << fmt(l.gamma, 4)
          << " g: |a| above it for " << fmt(l.e.time_above, 4) << " s, " << l.e.exceedances << " exceedances ("
          << fmt(l.e.cycles) << " cycles)\n";
    out << "regime        " << physics::regime_names.name(margin.regime)
        << " at the peak (Gamma = PGA/g = " << fmt(im.pga_g, 4) << "), " << fmt(std::abs(margin.margin), 3)
        << (margin.margin >= 0 ? " above " : " below ") << margin.nearest << " = " << fmt(margin.boundary, 4) << "\n";
  }
  return 0;
}

}  // namespace liquefy::cli
