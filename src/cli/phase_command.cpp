// `liquefy phase PATH...`: the paper's phase diagram of measured runs in the (f, Gamma) plane,
// each run marked by its measured regime, against the analytic boundaries of the scene; and
// how often the measured regime is the analytic one.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "liquefy/analysis/ensemble.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/io/chart_style.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "liquefy/physics/thresholds.hpp"

namespace liquefy::cli {
namespace {

namespace fs = std::filesystem;
using physics::Regime;

struct PhasePoint {
  std::string file;
  analysis::RunConditions conditions;
  analysis::RunClass measured;
  Regime predicted = Regime::rigid;
  physics::Thresholds thresholds;
  std::string scene;      // the scene's file, or for a run with its effective scene "FILE (effective scene)"
  std::string described;  // the scene in a few words, for the chart's title
  std::string ensemble;   // analysis::ensemble_key: runs sharing it are seeds of one grid point
  std::string seed;       // its seed ("" when none)
  // A run too short to have a regime matches no prediction.
  [[nodiscard]] bool match() const { return measured.is(predicted); }
};

// The scene a run names in its header, as written (relative to where `liquefy dem` ran): tried
// as given, then beside the CSV.
std::string scene_of(const analysis::Trajectory& t) {
  const auto it = t.meta.find("scene");
  if (it == t.meta.end())
    throw ConfigError(t.source, "scene", "is missing from the header ('# scene: path'): give --scene SCENE");
  const fs::path p(it->second);
  std::error_code ec;
  if (fs::exists(p, ec)) return p.string();
  const fs::path beside = fs::path(t.source).parent_path() / p;
  if (p.is_relative() && fs::exists(beside, ec)) return beside.string();
  throw ConfigError(t.source + ":" + std::to_string(t.meta_line.at("scene")), "scene",
                    "= '" + it->second + "' not found (tried as given and beside the CSV): give --scene SCENE");
}

// The thresholds for one run: the scene's medium and intruder, with the run's own bed (its
// measured porosity, its saturation) and the run's own immersed depth at rest (its h0, not
// the scene's immersed_fraction: the DEM's intruder settles where the bed holds it, a third
// immersed rather than the scene's half, which moves Gamma_GEL_im from 0.30 to 0.40), as the
// analytic model would see that run. h0 is clamped to the intruder (a dry bed's intruder
// rests above the reference level: h0 < 0, nothing immersed).
physics::Thresholds thresholds_for(const io::LoadedScene& scene, const analysis::RunConditions& c) {
  physics::Medium m = scene.scene.medium;
  if (c.porosity) m.porosity = *c.porosity;
  m.saturated = c.saturated;
  const auto& in = scene.scene.intruder;
  const double h0 = std::clamp(c.h0, 0.0, physics::shape_height(in.shape));
  return physics::compute_thresholds(m, in.shape, in.density, h0);
}

std::string name(Regime r) { return std::string(physics::regime_names.name(r)); }

// The (f, Gamma) diagram: the analytic regimes shaded, each run marked by its measured
// regime (so a marker off its band is a mismatch). Dry runs, whose bed has its own single
// boundary, get a panel of their own beside the saturated one rather than overprinting it.
// `shares` label the grid points run over several seeds ("3 seeds: 2 H.L., 1 rigid") beside
// their markers, which sit on one another there (a marker shows only the last seed drawn).
void plot_phase(const std::string& path, const std::vector<PhasePoint>& points, const physics::Thresholds& lines,
                const std::string& scene, const std::vector<std::pair<const PhasePoint*, std::string>>& shares) {
  const PhasePoint* dry = nullptr;
  for (const auto& p : points)
    if (!p.conditions.saturated && !dry) dry = &p;
  struct Kind {
    Regime regime;
    int look, pt;
    const char* title;
  };
  // Dark markers that stay visible on every band: blue squares, black dots, wine triangles.
  const Kind kinds[] = {{Regime::rigid, 0, 5, "measured rigid"},
                        {Regime::hl, 6, 7, "measured H.L."},
                        {Regime::gel, 8, 9, "measured G.E.L."}};
  double y0 = std::min(lines.gamma_hl, lines.gamma_gel_immersed), y1 = lines.gamma_gel;
  for (const auto& p : points) y0 = std::min(y0, p.conditions.gamma), y1 = std::max(y1, p.conditions.gamma);
  const std::pair<double, double> y_range{y0 / 1.6, y1 * 1.6};
  auto panel = [&](bool saturated, const physics::Thresholds& th) {
    io::XYChart c;
    c.title = saturated ? "saturated runs" : "dry runs (no H.L. band: one boundary, mu)";
    c.x_label = "f (Hz)";
    c.y_label = "Gamma = PGA / g (1)";
    c.log_y = true;
    c.y_range = y_range;
    c.key = io::KeyPlace::below;
    for (const auto& k : kinds) {
      io::XYSeries s = io::make_series(k.title, {}, {}, io::SeriesStyle::points, k.look);
      s.point_type = k.pt;
      for (const auto& p : points)
        if (p.conditions.saturated == saturated && p.measured.is(k.regime))
          s.x.push_back(p.conditions.frequency), s.y.push_back(p.conditions.gamma);
      if (!s.x.empty()) c.series.push_back(std::move(s));
    }
    double f_lo = INFINITY, f_hi = -INFINITY;
    for (const auto& p : points)
      f_lo = std::min(f_lo, p.conditions.frequency), f_hi = std::max(f_hi, p.conditions.frequency);
    // Hz: the label just beside its marker, on the side towards the middle (inside the frame,
    // clear of the bands' names at the right edge).
    const double nudge = 0.015 * std::max(f_hi - f_lo, 1.0), middle = 0.5 * (f_lo + f_hi);
    for (const auto& [p, text] : shares)
      if (p->conditions.saturated == saturated) {
        const double f = p->conditions.frequency;
        const bool left = f > middle;
        c.labels.push_back({text, left ? f - nudge : f + nudge, p->conditions.gamma, left});
      }
    if (saturated) {
      const double gel = std::max(th.gamma_hl, th.gamma_gel_immersed);
      c.hbands = {{"rigid", -INFINITY, th.gamma_hl, io::chart_style::rigid_fill},
                  {"H.L.", th.gamma_hl, gel, io::chart_style::hl_fill},
                  {"G.E.L.", gel, INFINITY, io::chart_style::gel_fill}};
      c.hlines = {{"Gamma_HL = " + fmt(th.gamma_hl, 4) + " (rigid | H.L.)", th.gamma_hl},
                  {"Gamma_GEL_im = " + fmt(th.gamma_gel_immersed, 4) + " (H.L. | G.E.L., immersed at rest)",
                   th.gamma_gel_immersed},
                  {"Gamma_GEL = " + fmt(th.gamma_gel, 4) + " (emerged intruder)", th.gamma_gel}};
    } else {
      c.hbands = {{"rigid", -INFINITY, th.gamma_gel, io::chart_style::rigid_fill},
                  {"G.E.L.", th.gamma_gel, INFINITY, io::chart_style::gel_fill}};
      c.hlines = {{"mu = " + fmt(th.gamma_gel, 4) + " (dry: rigid | G.E.L.)", th.gamma_gel}};
    }
    return c;
  };
  io::Figure f;
  f.title = "phase diagram: measured regime of each run, analytic regimes shaded (boundaries of " + scene + ")";
  f.panel_width = dry ? 640 : 900;
  f.panel_height = 600;
  const bool any_saturated =
      std::any_of(points.begin(), points.end(), [](const PhasePoint& p) { return p.conditions.saturated; });
  if (any_saturated) f.panels.push_back(panel(true, lines));
  if (dry) f.panels.push_back(panel(false, dry->thresholds));
  f.columns = static_cast<int>(f.panels.size());
  io::plot_figure(path, f);
}

}  // namespace

void setup_phase(CLI::App& app, PhaseOptions& o) {
  auto* cmd =
      app.add_subcommand("phase", "phase diagram of measured runs in (f, Gamma) against the analytic boundaries");
  cmd->add_option("paths", o.paths, "trajectory CSVs, or directories: every *.csv in them but index.csv")->required();
  cmd->add_option("--plot", o.plot_png, "write the phase diagram PNG (log Gamma axis)");
  cmd->add_option("--scene", o.scene, "scene for the analytic boundaries (default: each run's '# scene:')");
  cmd->add_option("--out", o.out_csv, "write the points with measured and predicted regime as CSV");
  cmd->add_flag("--json", o.json, "print one JSON object instead of the report");
  cmd->add_flag("--experiment", o.experiment, "experiments: rigid below a 10 % drop of chi (simulations: 5 %)");
  cmd->add_flag(
      "--allow-unrested", o.allow_unrested,
      "place runs whose intruder was not at rest when shaking began (rest: rested = false); refused otherwise");
}

int run_phase(const PhaseOptions& o, std::ostream& out) {
  const auto paths = expand_run_paths(o.paths, {o.out_csv, o.plot_png});
  {
    auto problems = outputs_among_inputs(paths, {{"--out", o.out_csv}, {"--plot", o.plot_png}});
    if (!o.scene.empty())
      for (const auto& p : output_clashes(o.scene, {{"--out", o.out_csv}, {"--plot", o.plot_png}}))
        problems.push_back(p);
    if (!problems.empty()) throw ConfigError(std::move(problems));
  }
  for (const auto* p : {&o.out_csv, &o.plot_png})
    if (!p->empty()) io::check_writable(*p);
  const auto criteria =
      analysis::regime_criteria(o.experiment ? analysis::DataKind::experiment : analysis::DataKind::simulation);

  std::map<std::string, io::LoadedScene> scenes;  // each scene loaded once
  const auto scene_at = [&](const std::string& path) -> const io::LoadedScene& {
    auto it = scenes.find(path);
    if (it == scenes.end()) it = scenes.emplace(path, load(SceneArgs{path, {}, false})).first;
    return it->second;
  };
  if (!o.scene.empty()) scene_at(o.scene);  // a bad --scene is reported before any run

  std::vector<ConfigProblem> problems;
  std::vector<PhasePoint> points;
  for (const auto& p : paths) {
    try {
      const auto t = io::read_trajectory_csv(p);
      if (auto bad = analysis::unrested_problem(t); bad && !o.allow_unrested) {
        problems.push_back(*bad);
        continue;
      }
      PhasePoint pt;
      pt.file = p;
      pt.conditions = analysis::run_conditions(t);
      pt.measured = analysis::classify_trajectory(t, criteria);
      pt.ensemble = analysis::ensemble_key(t);
      if (const auto s = t.meta.find("seed"); s != t.meta.end()) pt.seed = s->second;
      // The run's own effective scene when it has one (no scene file needed), else the file.
      const auto own = o.scene.empty() ? io::run_scene_of(t.header) : std::nullopt;
      if (own) {
        pt.scene = p + " (effective scene)";
        scenes.emplace(pt.scene, *own);
      } else {
        pt.scene = o.scene.empty() ? scene_of(t) : o.scene;
      }
      const auto& scene = scene_at(pt.scene);
      pt.described = own ? io::describe_scene(scene) : pt.scene;
      pt.thresholds = thresholds_for(scene, pt.conditions);
      pt.predicted = physics::classify(pt.conditions.gamma, pt.thresholds);
      points.push_back(std::move(pt));
    } catch (const ConfigError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  if (!problems.empty()) throw ConfigError(std::move(problems));

  // The lines drawn: the first saturated run's (a dry bed's coincide at mu), else the first run's.
  const PhasePoint* ref = &points.front();
  for (const auto& p : points)
    if (p.conditions.saturated) {
      ref = &p;
      break;
    }
  bool several = false;
  double gel_lo = ref->thresholds.gamma_gel_immersed, gel_hi = gel_lo;  // over the saturated runs
  for (const auto& p : points)
    if (p.conditions.saturated) {
      if (std::abs(p.thresholds.gamma_hl - ref->thresholds.gamma_hl) > 1e-9 ||
          std::abs(p.thresholds.gamma_gel_immersed - ref->thresholds.gamma_gel_immersed) > 1e-9)
        several = true;
      gel_lo = std::min(gel_lo, p.thresholds.gamma_gel_immersed);
      gel_hi = std::max(gel_hi, p.thresholds.gamma_gel_immersed);
    }
  long matches = 0;
  std::vector<std::string> mismatches;
  for (const auto& p : points) {
    if (p.match())
      ++matches;
    else
      mismatches.push_back(p.file + ": Gamma = " + fmt(p.conditions.gamma, 4) + ", f = " +
                           fmt(p.conditions.frequency, 4) + " Hz" + (p.conditions.saturated ? "" : " (dry)") +
                           ": measured " + p.measured.label() + ", predicted " + name(p.predicted));
  }
  const double share = static_cast<double>(matches) / static_cast<double>(points.size());

  // Grid points with >= 2 seeds: the share of their seeds in each regime (one realization per
  // point says nothing finer than its chaos; three say how often each regime came out).
  struct SeedShares {
    std::vector<std::size_t> members;
    long rigid = 0, hl = 0, gel = 0, too_short = 0;
  };
  std::vector<SeedShares> shares;
  std::vector<std::optional<std::size_t>> share_of(points.size());
  {
    std::map<std::string, std::size_t> by_key;
    std::vector<SeedShares> all;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (points[i].ensemble.empty()) continue;
      const auto [it, fresh] = by_key.emplace(points[i].ensemble, all.size());
      if (fresh) all.emplace_back();
      all[it->second].members.push_back(i);
    }
    for (auto& g : all) {
      std::set<std::string> seeds;
      for (std::size_t i : g.members) seeds.insert(points[i].seed);
      if (seeds.size() < 2) continue;
      for (std::size_t i : g.members) {
        const auto& m = points[i].measured;
        (m.too_short ? g.too_short : m.regime == Regime::rigid ? g.rigid : m.regime == Regime::hl ? g.hl : g.gel)++;
        share_of[i] = shares.size();
      }
      shares.push_back(std::move(g));
    }
  }
  auto share_line = [&](const SeedShares& g) {
    const auto& p = points[g.members.front()];
    const std::string n = std::to_string(g.members.size());
    return std::string(p.conditions.saturated ? "sat" : "dry") + " Gamma " + fmt(p.conditions.gamma, 4) + " f " +
           fmt(p.conditions.frequency, 4) + " Hz, " + n + " seeds: rigid " + std::to_string(g.rigid) + "/" + n +
           ", hl " + std::to_string(g.hl) + "/" + n + ", gel " + std::to_string(g.gel) + "/" + n +
           (g.too_short ? ", too_short " + std::to_string(g.too_short) + "/" + n : std::string()) + "; predicted " +
           name(p.predicted);
  };

  if (!o.out_csv.empty())
    io::write_atomically(o.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " phase: measured (DEM or experiment) and analytic regime per run\n"
         << "# units: f_Hz (Hz), gamma = PGA/g (1), pgv_m_s (m/s), chi_drop (1), accel_sd_m_s2 (m/s^2), gamma_hl and "
            "gamma_gel_im the run's analytic boundaries (1), h0_m the run's immersed depth at rest that "
            "gamma_gel_im is computed from (m); point_seeds and share_* (1): over the runs of the row's grid point "
            "when it has >= 2 seeds (the same effective scene but the seed), the fraction of them in each regime, else empty\n"
         << "file,saturated,f_Hz,gamma,pgv_m_s,regime_measured,regime_predicted,match,chi_drop,accel_sd_m_s2,gamma_hl,"
            "gamma_gel_im,h0_m,point_seeds,share_rigid,share_hl,share_gel\n";
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& p = points[i];
        os << (p.file.find_first_of(",\"") == std::string::npos ? p.file : "\"" + p.file + "\"") << ','
           << (p.conditions.saturated ? "true" : "false") << ',' << fmt(p.conditions.frequency, 9) << ','
           << fmt(p.conditions.gamma, 9) << ',' << fmt(p.conditions.pgv, 9) << ',' << p.measured.label() << ','
           << name(p.predicted) << ',' << (p.match() ? "true" : "false") << ',' << fmt(p.measured.chi_drop, 9) << ','
           << fmt(p.measured.accel_sd, 9) << ',' << fmt(p.thresholds.gamma_hl, 9) << ','
           << fmt(p.thresholds.gamma_gel_immersed, 9) << ',' << fmt(p.conditions.h0, 9);
        if (share_of[i]) {
          const auto& g = shares[*share_of[i]];
          const double n = static_cast<double>(g.members.size());
          os << ',' << g.members.size() << ',' << fmt(g.rigid / n, 6) << ',' << fmt(g.hl / n, 6) << ','
             << fmt(g.gel / n, 6);
        } else {
          os << ",,,,";
        }
        os << '\n';
      }
    });
  if (!o.plot_png.empty()) {
    std::vector<std::pair<const PhasePoint*, std::string>> labels;
    for (const auto& g : shares) {
      const long n = static_cast<long>(g.members.size());
      std::vector<std::pair<long, std::string>> counts{
          {g.hl, "H.L."}, {g.rigid, "rigid"}, {g.gel, "G.E.L."}, {g.too_short, "too short"}};
      std::stable_sort(counts.begin(), counts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      std::string text = std::to_string(n) + " seeds:";
      for (const auto& [k, what] : counts)
        if (k > 0) text += (text.back() == ':' ? " " : ", ") + std::to_string(k) + " " + what;
      labels.emplace_back(&points[g.members.front()], text);
    }
    plot_phase(o.plot_png, points, ref->thresholds, ref->described, labels);
  }

  const auto& th = ref->thresholds;
  if (o.json) {
    io::JsonObject j;
    j.add("runs", static_cast<long>(points.size()))
        .add("matches", matches)
        .add("share", share)
        .add("scene", ref->scene)
        .add("gamma_hl", th.gamma_hl)
        .add("gamma_gel_immersed", th.gamma_gel_immersed)
        .add("gamma_gel", th.gamma_gel)
        .add("several_boundaries", several)
        .add("mismatches", mismatches);
    std::vector<std::string> lines;
    for (const auto& g : shares) lines.push_back(share_line(g));
    j.add("seed_shares", lines);
    out << j.str() << "\n";
    return 0;
  }
  out << "runs         " << points.size() << " (boundaries from " << ref->scene
      << (ref->conditions.porosity ? ", porosity " + fmt(*ref->conditions.porosity, 4) + " from the run"
                                   : std::string())
      << ")\n"
      << "boundaries   Gamma_HL = " << fmt(th.gamma_hl, 4) << ", Gamma_GEL_im = " << fmt(th.gamma_gel_immersed, 4)
      << ", Gamma_GEL = " << fmt(th.gamma_gel, 4)
      << (several ? "  (runs differ: Gamma_GEL_im " + fmt(gel_lo, 4) + " .. " + fmt(gel_hi, 4) +
                        " over their h0; each run is judged by its own)"
                  : std::string())
      << "\n"
      << "h0           " << fmt(ref->conditions.h0, 4)
      << " m, each run's own immersed depth at rest (Gamma_GEL_im from it)\n"
      << "agreement    " << matches << " of " << points.size() << " runs (" << fmt(100 * share, 3)
      << " %): measured regime = analytic prediction\n";
  for (const auto& m : mismatches) out << "mismatch     " << m << "\n";
  for (const auto& g : shares) out << "seeds        " << share_line(g) << "\n";
  if (!o.out_csv.empty()) out << "wrote        " << o.out_csv << "\n";
  if (!o.plot_png.empty()) out << "wrote        " << o.plot_png << "\n";
  return 0;
}

}  // namespace liquefy::cli
