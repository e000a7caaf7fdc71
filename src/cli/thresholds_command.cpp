// `liquefy thresholds SCENE`: the analytic regime boundaries and, with shaking, the regime;
// `--plot` draws the scene's regime map (the boundaries against the intruder's density and
// immersion, and with shaking the (f, Gamma) plane), `--json` gives the map's curves too.
#include <algorithm>
#include <cmath>
#include <ostream>

#include "commands.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/chart_style.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/motion/intensity.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"

namespace liquefy::cli {
namespace {

// Where the shaking came from when it is not a sine: a record (its peak, and how long and
// how often it exceeds each boundary: motion::threshold_exposure, as `motion --scene`
// reports it), or an engineer's PGA and PGV (the sine they imply).
void print_shaking_source(std::ostream& out, const io::LoadedScene& loaded, const physics::Thresholds& t) {
  if (!loaded.implied_sine_note.empty()) out << "implied       " << loaded.implied_sine_note << "\n";
  if (!loaded.record) return;
  const auto& r = *loaded.record;
  const auto& m = r.prepared.motion;
  out << "record        " << r.path << ": PGA " << fmt(r.pga / standard_gravity, 4) << " g, PGV " << fmt(r.pgv, 4)
      << " m/s, " << fmt(m.duration(), 4) << " s (window " << r.prepared.window << ", scale x "
      << fmt(r.prepared.factor, 4) << "); the regime is the peak's\n";
  for (const auto& l : motion::threshold_exposure(m, t))
    out << "  " << l.name << std::string(14 - std::string(l.name).size(), ' ') << fmt(l.gamma, 4)
        << " g: |a| above it for " << fmt(l.e.time_above, 4) << " s, " << l.e.exceedances << " exceedances ("
        << fmt(l.e.cycles) << " cycles)\n";
}

void add_shaking_source_json(io::JsonObject& j, const io::LoadedScene& loaded, const physics::Thresholds& t) {
  if (!loaded.implied_sine_note.empty())
    j.add("implied_amplitude", loaded.scene.shaking->amplitude)
        .add("implied_frequency", loaded.scene.shaking->frequency);
  if (!loaded.record) return;
  const auto& r = *loaded.record;
  j.add("record", r.path)
      .add("pgv", r.pgv)
      .add("record_duration", r.prepared.motion.duration())
      .add("scale", r.prepared.factor);
  const auto levels = motion::threshold_exposure(r.prepared.motion, t);
  for (const auto& [key, l] : {std::pair{"hl", levels[0]}, std::pair{"gel", levels[1]}})
    j.add(std::string("time_above_") + key, l.e.time_above)
        .add(std::string("exceedances_") + key, l.e.exceedances)
        .add(std::string("cycles_") + key, l.e.cycles);
}

}  // namespace

void setup_thresholds(CLI::App& app, ThresholdsOptions& opts) {
  auto* cmd = app.add_subcommand("thresholds", "rho_eff and the rigid / H.L. / G.E.L. boundaries of a scene");
  add_scene_args(*cmd, opts.scene);
  add_motion_arg(*cmd, opts.motion);
  cmd->add_option("--plot", opts.plot_png, "write the scene's regime map PNG (needs gnuplot)");
  cmd->add_option("--calibration", opts.calibration,
                  "a calibration file (liquefy fit --out): the map shades the PGV range of its runs");
  cmd->add_flag("--map", opts.map, "with --json: the regime map's curves (map_* keys), drawn or not");
}

namespace {

// The regime map's curves: Gamma_GEL_im (the one boundary that moves) against the intruder's
// density over the pore fluid's at the scene's h0, and against the initial immersed volume
// fraction at the scene's density; each point is physics::compute_thresholds of that
// intruder, so the map is the thresholds command's own formulas, not a copy of them.
struct MapCurves {
  std::vector<double> rho_ratio, gamma_gel_im_rho;           // 1, rho_B / rho_w; 1
  std::vector<double> immersed_fraction, gamma_gel_im_frac;  // 1, V_im(h0) / V; 1
  double scene_ratio = 0.0, scene_fraction = 0.0;            // 1
};

MapCurves map_curves(const physics::Scene& s) {
  MapCurves c;
  const auto& in = s.intruder;
  const double rho_w = s.medium.fluid_density, V = physics::volume(in.shape);
  c.scene_ratio = in.density / rho_w;
  c.scene_fraction = physics::immersed_volume(in.shape, in.initial_depth) / V;
  // rho_B / rho_w over 0.1 .. 10 (cork to steel), widened to hold the scene: 121 log steps.
  const double r0 = std::min(0.1, c.scene_ratio / 3.0), r1 = std::max(10.0, 3.0 * c.scene_ratio);
  for (int k = 0; k <= 120; ++k) {
    const double r = r0 * std::pow(r1 / r0, k / 120.0);
    c.rho_ratio.push_back(r);
    c.gamma_gel_im_rho.push_back(
        physics::compute_thresholds(s.medium, in.shape, r * rho_w, in.initial_depth).gamma_gel_immersed);
  }
  for (int k = 0; k <= 100; ++k) {
    const double f = k / 100.0;
    const double h0 = physics::depth_for_immersed_volume(in.shape, f * V);
    c.immersed_fraction.push_back(f);
    c.gamma_gel_im_frac.push_back(physics::compute_thresholds(s.medium, in.shape, in.density, h0).gamma_gel_immersed);
  }
  return c;
}

std::string regime_text(physics::Regime r) {
  return r == physics::Regime::rigid ? "rigid" : r == physics::Regime::hl ? "H.L." : "G.E.L.";
}

// One panel of the map: Gamma (log) against x, the regimes shaded between the boundary
// curves. Where Gamma_GEL_im <= 0 the intruder cannot rest at that immersion (buoyancy on
// its immersed part exceeds its weight): left blank and said so.
io::XYChart map_panel(const physics::Scene& s, const physics::Thresholds& t, const std::vector<double>& x,
                      const std::vector<double>& gel_im, double scene_x, const std::string& x_label, bool log_x,
                      std::pair<double, double> y_range) {
  io::XYChart c;
  c.x_label = x_label;
  c.y_label = "Gamma = PGA / g (1)";
  c.log_x = log_x;
  c.log_y = true;
  c.key = io::KeyPlace::below;
  c.x_range = std::pair{x.front(), x.back()};
  c.y_range = y_range;
  const double bottom = y_range.first, top = y_range.second;
  io::XYSeries rigid = io::make_series("rigid", {}, {}, io::SeriesStyle::band);
  io::XYSeries hl = io::make_series("H.L.", {}, {}, io::SeriesStyle::band);
  io::XYSeries gel = io::make_series("G.E.L.", {}, {}, io::SeriesStyle::band);
  rigid.rgb = io::chart_style::rigid_fill, hl.rgb = io::chart_style::hl_fill, gel.rgb = io::chart_style::gel_fill;
  io::XYSeries curve = io::make_series("", {}, {});
  double blank_lo = INFINITY, blank_hi = -INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const bool saturated = s.medium.saturated;
    if (saturated && !(gel_im[i] > 0.0)) {
      blank_lo = std::min(blank_lo, x[i]), blank_hi = std::max(blank_hi, x[i]);
      continue;
    }
    const double upper = saturated ? std::max(t.gamma_hl, gel_im[i]) : t.gamma_gel;
    const double lower = saturated ? t.gamma_hl : t.gamma_gel;
    for (auto* b : {&rigid, &hl, &gel}) b->x.push_back(x[i]);
    rigid.y.push_back(bottom), rigid.y_high.push_back(lower);
    hl.y.push_back(lower), hl.y_high.push_back(upper);
    gel.y.push_back(upper), gel.y_high.push_back(top);
    if (saturated) curve.x.push_back(x[i]), curve.y.push_back(gel_im[i]);
  }
  c.series = {rigid};
  if (s.medium.saturated) c.series.push_back(hl);
  c.series.push_back(gel);
  if (s.medium.saturated) {
    curve.title = "Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B)): H.L. | G.E.L. (" + fmt(t.gamma_gel_immersed, 4) +
                  " for the scene)";
    curve.look = 1;
    c.series.push_back(curve);
    c.hlines = {{"Gamma_HL = mu (rho_s - rho_w) / rho_s = " + fmt(t.gamma_hl, 4) + ": rigid | H.L.", t.gamma_hl},
                {"Gamma_GEL = mu = " + fmt(t.gamma_gel, 4) + ": H.L. | G.E.L. for an emerged intruder", t.gamma_gel}};
    // Named where the blank is wide enough to hold the words (a fifth of the axis).
    const auto pos = [&](double v) {
      return log_x ? std::log(v / x.front()) / std::log(x.back() / x.front())
                   : (v - x.front()) / (x.back() - x.front());
    };
    if (blank_lo <= blank_hi && pos(blank_hi) - pos(blank_lo) > 0.2) {
      c.labels.push_back({"cannot rest at h0", log_x ? std::sqrt(blank_lo * blank_hi) : 0.5 * (blank_lo + blank_hi),
                          std::sqrt(bottom * top)});
      c.labels.back().centred = true;
    }
  } else {
    c.hlines = {
        {"dry: Gamma_GEL = mu = " + fmt(t.gamma_gel, 4) + ": rigid | G.E.L. (no H.L. band, no buoyancy)", t.gamma_gel}};
  }
  // The scene's own point (with shaking), else its abscissa as a vertical line.
  if (s.shaking) {
    const double gamma = s.shaking->gamma();
    auto p = io::make_series("this scene: Gamma " + fmt(gamma, 3) + ", " + regime_text(physics::classify(gamma, t)),
                             {scene_x}, {gamma}, io::SeriesStyle::points, 6);
    p.point_type = 7;
    c.series.push_back(p);
  } else {
    auto v = io::make_series("this scene (no shaking: no Gamma)", {scene_x, scene_x}, {bottom, top},
                             io::SeriesStyle::line, 6);
    v.dashed = true;
    c.series.push_back(v);
  }
  return c;
}

// The (f, Gamma) plane of a scene with shaking: the regimes (constant in f), lines of
// constant PGV = Gamma g / (2 pi f), the shaking point and, with a calibration, the PGV
// range of its runs (where its C was measured).
io::XYChart shaking_panel(const physics::Scene& s, const physics::Thresholds& t, const io::Calibration* cal,
                          std::pair<double, double> y_range) {
  const auto& sh = *s.shaking;
  io::XYChart c;
  c.title = "the shaking: (f, Gamma) plane";
  c.x_label = "f (Hz)";
  c.y_label = "Gamma = PGA / g (1)";
  c.log_x = c.log_y = true;
  c.key = io::KeyPlace::below;
  const double f0 = std::max(1e-3, sh.frequency / 10.0), f1 = std::min(1e4, sh.frequency * 10.0);
  c.x_range = std::pair{f0, f1};
  c.y_range = y_range;
  const double gel = s.medium.saturated ? std::max(t.gamma_hl, t.gamma_gel_immersed) : t.gamma_gel;
  const double hl = s.medium.saturated ? t.gamma_hl : t.gamma_gel;
  c.hbands = {{"rigid", -INFINITY, hl, io::chart_style::rigid_fill}};
  if (gel > hl) c.hbands.push_back({"H.L.", hl, gel, io::chart_style::hl_fill});
  c.hbands.push_back({"G.E.L.", gel, INFINITY, io::chart_style::gel_fill});
  // Gamma of a sinusoid of this PGV at f: A = PGV / w, Gamma = A w^2 / g (physics::Shaking).
  auto gamma_at = [](double pgv, double f) { return physics::Shaking{pgv / (2.0 * pi * f), f, {}}.gamma(); };
  std::vector<double> fs;
  for (int k = 0; k <= 40; ++k) fs.push_back(f0 * std::pow(f1 / f0, k / 40.0));
  if (cal && !cal->runs.empty()) {
    double v0 = INFINITY, v1 = -INFINITY;
    for (const auto& r : cal->runs) v0 = std::min(v0, r.pgv_m_s), v1 = std::max(v1, r.pgv_m_s);
    auto band = io::make_series("calibrated PGV range of C: " + fmt(v0, 3) + " .. " + fmt(v1, 3) + " m/s", {}, {},
                                io::SeriesStyle::band);
    band.rgb = "#7fbf7f";
    for (double f : fs) band.x.push_back(f), band.y.push_back(gamma_at(v0, f)), band.y_high.push_back(gamma_at(v1, f));
    c.series.push_back(band);
  }
  // Constant-PGV lines at the decades, each labelled where it leaves the plot's top or right.
  bool first = true;
  for (int d = -5; d <= 2; ++d) {
    const double pgv = std::pow(10.0, d);
    auto line =
        io::make_series(first ? "constant PGV = Gamma g / (2 pi f), labelled" : "", {}, {}, io::SeriesStyle::line, 6);
    line.rgb = "#6b6b6b";
    line.dash = 3;
    for (double f : fs) line.x.push_back(f), line.y.push_back(gamma_at(pgv, f));
    const double g_end = gamma_at(pgv, f1);
    const double f_top = y_range.second * standard_gravity / (2.0 * pi * pgv);  // f where Gamma = top
    if (g_end < y_range.first || f_top < f0) continue;                          // the line misses the plot
    if (f_top < f1)
      c.labels.push_back({"PGV " + io::chart_style::eng(pgv) + " m/s", f_top / 1.15, y_range.second / 1.3, true});
    else
      c.labels.push_back({"PGV " + io::chart_style::eng(pgv) + " m/s", f1 / 1.05, g_end * 1.15, true});
    c.series.push_back(line);
    first = false;
  }
  auto p = io::make_series("this scene: f " + fmt(sh.frequency, 3) + " Hz, Gamma " + fmt(sh.gamma(), 3) + ", PGV " +
                               fmt(sh.pgv(), 3) + " m/s",
                           {sh.frequency}, {sh.gamma()}, io::SeriesStyle::points, 6);
  p.point_type = 7;
  c.series.push_back(p);
  // The boundaries in the looks of the other panels: Gamma_HL black dashed, Gamma_GEL_im the
  // curve's colour (here constant: the scene's intruder).
  if (s.medium.saturated) {
    c.hlines = {{"Gamma_HL = " + fmt(t.gamma_hl, 4) + ": rigid | H.L.", t.gamma_hl}};
    auto im = io::make_series("Gamma_GEL_im = " + fmt(t.gamma_gel_immersed, 4) + ": H.L. | G.E.L.", {f0, f1},
                              {t.gamma_gel_immersed, t.gamma_gel_immersed}, io::SeriesStyle::line, 1);
    c.series.insert(c.series.end() - 1, im);
  } else {
    c.hlines = {{"dry: Gamma_GEL = mu = " + fmt(t.gamma_gel, 4) + ": rigid | G.E.L.", t.gamma_gel}};
  }
  return c;
}

void plot_regime_map(const std::string& path, const io::LoadedScene& loaded, const physics::Thresholds& t,
                     const MapCurves& m, const io::Calibration* cal) {
  const auto& s = loaded.scene;
  double lo = std::min(t.gamma_hl, t.gamma_gel_immersed > 0 ? t.gamma_gel_immersed : t.gamma_hl), hi = t.gamma_gel;
  if (s.shaking) lo = std::min(lo, s.shaking->gamma()), hi = std::max(hi, s.shaking->gamma());
  const std::pair<double, double> y_range{std::max(1e-6, lo / 5.0), std::min(1e4, hi * 5.0)};
  io::Figure f;
  f.title = "regime map of " + loaded.source +
            (s.medium.saturated ? ": rigid | H.L. | G.E.L." : ": dry, rigid | G.E.L.") +
            " (rho_w = " + fmt(s.medium.fluid_density, 4) + " kg/m^3, mu = " + fmt(s.medium.friction, 3) + ")";
  f.panel_width = 620;
  f.panel_height = 620;  // the key below holds the boundaries' formulas
  auto by_rho = map_panel(s, t, m.rho_ratio, m.gamma_gel_im_rho, m.scene_ratio,
                          "rho_B / rho_w, intruder density over the fluid's (1)", true, y_range);
  by_rho.title = "against the intruder's density (immersed fraction " + fmt(m.scene_fraction, 3) + " as the scene's)";
  auto by_frac = map_panel(s, t, m.immersed_fraction, m.gamma_gel_im_frac, m.scene_fraction,
                           "V_im(h0) / V, initial immersed fraction (1)", false, y_range);
  by_frac.title = "against the initial immersion (rho_B / rho_w " + fmt(m.scene_ratio, 3) + " as the scene's)";
  f.panels = {by_rho, by_frac};
  if (s.shaking) f.panels.push_back(shaking_panel(s, t, cal, y_range));
  f.columns = static_cast<int>(f.panels.size());
  io::plot_figure(path, f);
}

std::vector<std::optional<double>> optional_list(const std::vector<double>& v) { return {v.begin(), v.end()}; }

}  // namespace

int run_thresholds(const ThresholdsOptions& opts, std::ostream& out) {
  std::vector<ConfigProblem> problems = output_clashes(opts.scene.scene, {{"--plot", opts.plot_png}});
  if (!opts.calibration.empty() && opts.calibration == opts.plot_png)
    problems.push_back({"", "--plot", "= '" + opts.plot_png + "' is the --calibration file: give another path"});
  const auto loaded = load_reporting(opts.scene, std::move(problems), opts.motion);
  if (!opts.plot_png.empty()) io::check_writable(opts.plot_png);
  std::optional<io::Calibration> calibration;
  if (!opts.calibration.empty()) calibration = io::read_calibration(opts.calibration);
  const auto& s = loaded.scene;
  const auto t = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const double g = standard_gravity;
  const MapCurves curves = map_curves(s);
  if (!opts.plot_png.empty()) plot_regime_map(opts.plot_png, loaded, t, curves, calibration ? &*calibration : nullptr);

  if (opts.scene.json) {
    io::JsonObject j;
    j.add("scene", loaded.source)
        .add("saturated", s.medium.saturated)
        .add("rho_eff", t.rho_eff)
        .add("gamma_hl", t.gamma_hl)
        .add("gamma_gel", t.gamma_gel)
        .add("gamma_gel_immersed", t.gamma_gel_immersed)
        .add("pga_hl", t.gamma_hl * g)
        .add("pga_gel", t.gamma_gel * g)
        .add("pga_gel_immersed", t.gamma_gel_immersed * g);
    if (s.shaking) {
      const auto m = physics::regime_margin(s.shaking->gamma(), t);
      j.add("gamma", s.shaking->gamma())
          .add("pga", s.shaking->pga())
          .add("regime", std::string(physics::regime_names.name(m.regime)))
          .add("nearest_boundary", std::string(m.nearest))
          .add("margin", m.margin);
      add_shaking_source_json(j, loaded, t);
    }
    // The regime map's boundary curves (what --plot draws), so others can redraw them:
    // Gamma_GEL_im against rho_B / rho_w at the scene's h0, and against the immersed
    // fraction at the scene's density; Gamma_HL and Gamma_GEL are constant on both. Only
    // when asked: the plain object keeps the keys the Python module's thresholds() mirrors.
    if (opts.map || !opts.plot_png.empty()) {
      j.add("map_rho_ratio", optional_list(curves.rho_ratio))
          .add("map_gamma_gel_immersed_by_rho_ratio", optional_list(curves.gamma_gel_im_rho))
          .add("map_immersed_fraction", optional_list(curves.immersed_fraction))
          .add("map_gamma_gel_immersed_by_fraction", optional_list(curves.gamma_gel_im_frac))
          .add("map_scene_rho_ratio", curves.scene_ratio)
          .add("map_scene_immersed_fraction", curves.scene_fraction);
    }
    if (!opts.plot_png.empty()) j.add("plot", opts.plot_png);
    out << j.str() << "\n";
    return 0;
  }

  auto row = [&](const char* name, double gamma, const char* what) {
    out << "  " << name << std::string(14 - std::string(name).size(), ' ') << fmt(gamma, 4)
        << std::string(10 - std::min<std::size_t>(9, fmt(gamma, 4).size()), ' ') << "PGA " << fmt(gamma * g, 4)
        << " m/s^2 = " << fmt(gamma, 4) << " g   " << what << "\n";
  };
  out << "scene         " << loaded.source << "\n";
  out << "medium        " << (s.medium.saturated ? "saturated" : "dry") << ", rho_eff = " << fmt(t.rho_eff) << " kg/m^3"
      << (s.medium.saturated ? "  (phi rho_w + (1 - phi) rho_s)" : "  (bulk: (1 - phi) rho_s)") << "\n";
  out << "boundaries (Gamma = PGA / g):\n";
  if (s.medium.saturated) {
    row("Gamma_HL", t.gamma_hl, "rigid | H.L.: mu (rho_s - rho_w) / rho_s");
    row("Gamma_GEL", t.gamma_gel, "H.L. | G.E.L., emerged intruder: mu");
    row("Gamma_GEL_im", t.gamma_gel_immersed,
        "H.L. | G.E.L., as immersed at rest: mu (1 - V_im(h0) rho_w / (V rho_B))");
    if (t.gamma_gel_immersed <= t.gamma_hl) out << "  no H.L. band: the medium goes from rigid straight to G.E.L.\n";
  } else {
    // eq. thresholddry: no water buoys grains or intruder, so all three boundaries are mu.
    row("Gamma_HL", t.gamma_hl, "rigid | G.E.L. (dry): mu");
    row("Gamma_GEL", t.gamma_gel, "rigid | G.E.L. (dry): mu");
    row("Gamma_GEL_im", t.gamma_gel_immersed, "rigid | G.E.L. (dry): mu, no buoyancy");
    out << "  dry: no H.L. band: rigid | G.E.L. at mu = " << fmt(s.medium.friction, 4) << "\n";
  }
  if (s.shaking) {
    const double gamma = s.shaking->gamma();
    const auto m = physics::regime_margin(gamma, t);
    out << "shaking       Gamma = " << fmt(gamma, 4) << " (PGA " << fmt(s.shaking->pga(), 4) << " m/s^2)\n";
    out << "regime        " << physics::regime_names.name(m.regime) << ", " << fmt(std::abs(m.margin), 3)
        << (m.margin >= 0 ? " above " : " below ") << m.nearest << " = " << fmt(m.boundary, 4) << "\n";
    print_shaking_source(out, loaded, t);
  } else {
    out << "shaking       none in the scene: add [shaking] amplitude and frequency for a regime\n";
  }
  if (!opts.plot_png.empty()) out << "wrote         " << opts.plot_png << "\n";
  return 0;
}

}  // namespace liquefy::cli
