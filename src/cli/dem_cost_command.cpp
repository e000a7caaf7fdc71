// `liquefy chart dem-cost SCENE`: which DEM scene is enough. One H.L. shaking run at a few
// time steps, grain counts and box widths around the scene's own, each analysed like a
// measured run (regime, t_half, the time to half the final settlement, final depth over
// isostasy) and charted against its cost; each series' reference is its most refined run. Runs are kept in --runs DIR
// (one CSV each, written atomically), so an interrupted chart resumes and a finished one is redrawn without running
// anything.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "dem_job.hpp"
#include "liquefy/analysis/ensemble.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/sweep.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "progress.hpp"
#include "worker_pool.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

namespace {

// One run of the chart: which series it belongs to and the scene it runs.
struct Variant {
  std::string series;  // dt | grains | width
  std::string name;    // file stem
  dem::DemScene scene;
  bool shares_base_bed = false;  // dt variants shake the base scene's bed: only dt differs
  std::string refused;           // why the scene cannot run (dt past the stability limit)
};

std::string variant_name(const dem::DemScene& s) {
  return "dt" + fmt(s.dt(), 3) + "_n" + std::to_string(s.count) + "_w" + fmt(s.box_width, 4);
}

std::vector<Variant> plan_variants(const dem::DemScene& base, const std::vector<double>& dts,
                                   const std::vector<double>& grains, const std::vector<double>& widths) {
  std::vector<Variant> out;
  auto add = [&](const std::string& series, dem::DemScene s, bool shared) {
    Variant v{series, variant_name(s), s, shared, ""};
    if (auto ps = s.problems(); !ps.empty()) v.refused = ps.front().str();
    out.push_back(std::move(v));
  };
  for (double dt : dts) {
    dem::DemScene s = base;
    s.time_step = dt;
    add("dt", s, true);
  }
  for (double n : grains) {
    dem::DemScene s = base;
    s.count = static_cast<int>(std::lround(n));
    add("grains", s, false);
  }
  // Wider boxes keep the bed's depth: the grain count scales with the width.
  for (double w : widths) {
    dem::DemScene s = base;
    s.box_width = w;
    s.count = static_cast<int>(std::lround(base.count * w / base.box_width));
    add("width", s, false);
  }
  return out;
}

struct Outcome {
  std::string status = "missing";  // ok | unstable | unrested | refused | missing
  std::string regime, why;
  double cpu_s = NAN, wall_s = NAN, particle_steps = NAN, t_half = NAN, t_50 = NAN, h_over_iso = NAN;
};

// CPU seconds of the calling thread: a run's cost on one core, whatever else the machine
// runs meanwhile (each run has one thread; wall time on a shared machine is not its cost).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string key_hex(std::uint64_t k) { return hex16(k); }

using analysis::half_settlement_time;  // t_50 (s), liquefy/analysis/ensemble.hpp

// The outcome of a finished run from its CSV alone, so a resumed chart needs no state.
Outcome read_outcome(const std::string& csv, std::uint64_t key) {
  Outcome o;
  const auto traj = io::read_trajectory_csv(csv);
  auto meta = [&](const std::string& k) -> std::optional<std::string> {
    const auto it = traj.meta.find(k);
    return it == traj.meta.end() ? std::nullopt : std::optional<std::string>(it->second);
  };
  if (meta("dem_cost.key") != key_hex(key))
    throw ConfigError(
        csv, "dem_cost.key",
        "is not a run of this chart (another scene, shaking or duration): remove it or give another --runs");
  // The chart's own header fields: a missing one is NaN (drawn as not available), a garbled
  // one an error naming the file and the field.
  auto number = [&](const std::string& k) -> double {
    const auto text = meta(k);
    if (!text) return NAN;
    char* end = nullptr;
    const double x = std::strtod(text->c_str(), &end);
    if (text->empty() || end != text->c_str() + text->size() || !std::isfinite(x))
      throw ConfigError(csv, k,
                        "= '" + *text + "' is not a finite number (the chart's header: remove the run to redo it)");
    return x;
  };
  o.cpu_s = number("dem_cost.cpu_s");
  o.wall_s = number("dem_cost.wall_s");
  o.particle_steps = number("dem_cost.particle_steps");
  o.status = meta("dem_cost.status").value_or("ok");
  if (meta("dem_cost.resumed") == "true")
    o.why = "resumed from a checkpoint: its cost counts only the part after the resume";
  // Not at rest when shaking began: its sinking is partly the settling's, so it is listed,
  // not measured, and never a series' reference.
  if (meta("rest.rested") == "false") {
    o.status = "unrested";
    o.why = "the intruder was not at rest when shaking began (kinetic energy " +
            meta("rest.intruder_ke_J").value_or("?") + " J, threshold " +
            meta("rest.intruder_threshold_J").value_or("?") + " J)";
    return o;
  }
  analysis::AnalysisOptions ao;
  ao.h_inf_from_final = true;  // the bundled DEM levels off short of isostasy
  const auto a = analysis::analyze_trajectory(traj, ao);
  o.regime = physics::regime_names.name(a.cls.regime);
  o.t_50 = half_settlement_time(traj);
  if (a.half_life.ok())
    o.t_half = a.half_life.t_half;
  else
    o.why += (o.why.empty() ? "" : "; ") + a.half_life.why;
  o.h_over_iso = number("dem_cost.h_final_over_iso");
  return o;
}

// A free-text CSV field: quoted, inner quotes doubled (RFC 4180).
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

double relative(double x, double ref) {
  return std::isfinite(x) && std::isfinite(ref) && ref != 0 ? std::abs(x / ref - 1.0) : NAN;
}

}  // namespace

int run_dem_cost(const ChartCommandOptions& opts, std::ostream& out) {
  const auto loaded = load(opts.scene);
  if (!loaded.dem)
    throw ConfigError(loaded.source, "dem", "table is missing: dem-cost needs [dem] (see models/paper_dem.toml)");
  const dem::DemScene& base = *loaded.dem;
  const auto& sh = loaded.scene.shaking;
  std::vector<ConfigProblem> problems;
  auto grid = [&](const std::string& flag, const std::string& spec, double lo, double hi,
                  std::vector<double> fallback) {
    if (spec.empty()) return fallback;
    try {
      return io::parse_grid(flag, spec, lo, hi);
    } catch (const ConfigError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
      return std::vector<double>{};
    }
  };
  const double dt0 = base.dt();
  // Default axes: half and 1.5 times the scene's step (the stability limit is near 1.5 dt on
  // the bundled scenes), a quarter and half the grains, half the box width.
  const auto dts = grid("--dt", opts.dt, 1e-9, 1e-3, {dt0 / 2, dt0, 1.5 * dt0});
  const auto grains = grid("--grains", opts.grains, 10, 1e6,
                           {std::round(base.count / 4.0), std::round(base.count / 2.0), double(base.count)});
  const auto widths = grid("--width", opts.width, 1e-3, 100, {base.box_width / 2, base.box_width});
  const double frequency = opts.frequency.value_or(sh ? sh->frequency : 0.0);
  const double duration = opts.duration.value_or(sh ? sh->duration.value_or(0.0) : 0.0);
  if (!(frequency > 0 && frequency <= 1e4))
    problems.push_back({"", "--frequency", "is required (Hz, 0 < f <= 1e4): give it or [shaking] frequency"});
  if (!(duration > 0 && duration <= 1e4))
    problems.push_back({"", "--duration", "is required (s, 0 < duration <= 1e4): give it or [shaking] duration"});
  if (!(opts.gamma > 0 && opts.gamma <= 20))
    problems.push_back({"", "--gamma", "= " + fmt(opts.gamma) + " violates 0 < gamma <= 20"});
  if (opts.runs_dir.empty())
    problems.push_back({"", "--runs", "is required: the directory that keeps the chart's DEM runs"});
  if (opts.jobs < 0 || opts.jobs > 256)
    problems.push_back({"", "--jobs", "= " + std::to_string(opts.jobs) + " violates 0 <= jobs <= 256"});
  if (!problems.empty()) throw ConfigError(std::move(problems));

  const double omega = 2 * pi * frequency;
  const dem::ShakeSpec shake{opts.gamma * standard_gravity / (omega * omega), frequency, duration};
  const auto variants = plan_variants(base, dts, grains, widths);
  const fs::path dir = opts.runs_dir;
  fs::create_directories(dir / "checkpoints");
  auto key_of = [&](const Variant& v) {
    return Fnv1a(io::sweep_key(v.scene, duration)).value(shake.amplitude).value(frequency).digest();
  };

  // The scene's own run belongs to every series: run once per name.
  std::vector<const Variant*> todo;
  for (const auto& v : variants)
    if (v.refused.empty() && !fs::exists(dir / (v.name + ".csv")) &&
        std::none_of(todo.begin(), todo.end(), [&](const Variant* t) { return t->name == v.name; }))
      todo.push_back(&v);
  const int jobs = opts.jobs > 0 ? opts.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::cerr << "liquefy: dem-cost of " << variants.size() << " runs at Gamma = " << fmt(opts.gamma, 3) << ", "
            << fmt(frequency, 3) << " Hz, " << fmt(duration, 3) << " s: " << todo.size() << " to run, " << jobs
            << " side by side\n";

  // Below 1000 grains a step is too short to share between threads (as `dem` and `sweep`).
  auto pack_threads = [&](const dem::DemScene& s) { return s.count < 1000 ? 1 : jobs; };
  // Runs side by side, one thread each (runs of a few thousand grains share cores badly).
  ProgressBar bar(!opts.no_progress);
  std::mutex m;
  std::optional<dem::Bed> base_bed;
  auto work = [&](std::size_t i, std::size_t) {
    const Variant& v = *todo[i];
    const double cpu0 = thread_cpu_s();
    double bed_cpu = 0.0, bed_wall = 0.0;  // packing is not the run's cost (beds are cached)
    DemJob job{loaded.source,
               &v.scene,
               shake,
               1,
               (dir / (v.name + ".csv")).string(),
               "",
               "",
               (dir / "checkpoints" / (v.name + ".ckpt")).string(),
               0.05,
               60.0,
               {}};
    // A setting whose intruder never comes to rest is an outcome of that setting: it is
    // run, and listed as unrested rather than measured.
    job.allow_unrested = true;
    job.extra_header = [&](const DemJobResult& r) {
      const auto h = r.summary.h_final_over_iso;
      return std::vector<std::string>{"dem_cost: key = " + key_hex(key_of(v)) +
                                      ", cpu_s = " + fmt(thread_cpu_s() - cpu0 - bed_cpu, 6) +
                                      ", wall_s = " + fmt(r.wall_s - bed_wall, 6) +
                                      ", particle_steps = " + std::to_string(r.summary.particle_steps) +
                                      (h ? ", h_final_over_iso = " + fmt(*h, 8) : std::string()) +
                                      // A resumed run's cost counts only what ran after the resume.
                                      ", resumed = " + (r.resumed ? "true" : "false") + ", status = " +
                                      (r.failure                ? "unstable"
                                       : !r.summary.rest.rested ? "unrested"
                                                                : "ok")};
    };
    auto bed = [&]() -> dem::Bed {
      const double c0 = thread_cpu_s();
      const auto w0 = std::chrono::steady_clock::now();
      std::lock_guard lock(m);  // one packing at a time: packing uses every core
      if (!v.shares_base_bed) {
        auto b = cached_or_packed_bed(v.scene, opts.bed_cache, pack_threads(v.scene), {});
        bed_cpu = thread_cpu_s() - c0,
        bed_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        return b;
      }
      if (!base_bed) base_bed = cached_or_packed_bed(base, opts.bed_cache, pack_threads(base), {});
      bed_cpu = thread_cpu_s() - c0,
      bed_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      return *base_bed;
    };
    run_dem_job(job, bed, {});
  };
  try {
    run_pool(todo.size(), jobs, work, [&](std::size_t finished) {
      bar.line("dem-cost " + std::to_string(finished) + "/" + std::to_string(todo.size()) + " runs  wall " +
               fmt(bar.elapsed(), 3) + " s");
    });
  } catch (...) {
    bar.done();
    throw;
  }
  bar.done();

  // Every run's outcome from its file; each series against its most refined run.
  std::vector<Outcome> outcomes;
  for (const auto& v : variants) {
    Outcome o;
    if (!v.refused.empty())
      o.status = "refused", o.why = v.refused;
    else
      o = read_outcome((dir / (v.name + ".csv")).string(), key_of(v));
    outcomes.push_back(o);
  }
  auto refinement = [](const Variant& v) {
    return v.series == "dt" ? -v.scene.dt() : v.series == "grains" ? double(v.scene.count) : v.scene.box_width;
  };
  std::map<std::string, std::size_t> ref;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if (outcomes[i].status != "ok") continue;
    const auto it = ref.find(variants[i].series);
    if (it == ref.end() || refinement(variants[i]) > refinement(variants[it->second])) ref[variants[i].series] = i;
  }
  struct Row {
    double t_err = NAN, t50_err = NAN, h_err = NAN;
    bool regime_same = false;
  };
  std::vector<Row> rows(variants.size());
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const auto it = ref.find(variants[i].series);
    if (it == ref.end() || outcomes[i].status != "ok") continue;
    const auto& r = outcomes[it->second];
    rows[i] = {relative(outcomes[i].t_half, r.t_half), relative(outcomes[i].t_50, r.t_50),
               std::abs(outcomes[i].h_over_iso - r.h_over_iso), outcomes[i].regime == r.regime};
  }

  const std::string title = loaded.source + ": DEM accuracy against cost, Gamma " + fmt(opts.gamma, 3) + " at " +
                            fmt(frequency, 3) + " Hz for " + fmt(duration, 3) + " s";
  if (!opts.out_csv.empty())
    io::write_atomically(opts.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " chart dem-cost\n# " << title
         << "; reference: each series' most refined run\n";
      os << "# units: dt_s (s), box_width_m (m), cpu_s one core's time for the run, settling and shaking, packing excluded (s), "
            "wall_s its wall time (s), t_half_s the paper's half-life (s), t_50_s time to half the final settlement (s), "
            "h_final_over_iso (1), *_rel_err |x / x_ref - 1| (1), h_final_over_iso_err |h/h_iso - ref| (1); empty: not available\n";
      os << "series,run,dt_s,grains,box_width_m,status,regime,cpu_s,wall_s,particle_steps,t_half_s,t_50_s,h_final_over_iso,t_half_rel_err,"
            "t_50_rel_err,h_final_over_iso_err,regime_as_reference,note\n";
      auto num = [](double x) { return std::isfinite(x) ? fmt(x, 8) : std::string(); };
      for (std::size_t i = 0; i < variants.size(); ++i) {
        const auto& v = variants[i];
        const auto& o = outcomes[i];
        os << v.series << ',' << v.name << ',' << fmt(v.scene.dt(), 6) << ',' << v.scene.count << ','
           << fmt(v.scene.box_width, 6) << ',' << o.status << ',' << o.regime << ',' << num(o.cpu_s) << ','
           << num(o.wall_s) << ',' << num(o.particle_steps) << ',' << num(o.t_half) << ',' << num(o.t_50) << ','
           << num(o.h_over_iso) << ',' << num(rows[i].t_err) << ',' << num(rows[i].t50_err) << ',' << num(rows[i].h_err)
           << ',' << (o.status == "ok" ? (rows[i].regime_same ? "true" : "false") : "") << ',' << quoted(o.why) << '\n';
      }
    });
  // Two panels: each run's error against its cost (a reference has no error, so it is not
  // on the log axis: drawing it at a made-up floor made every line plunge), and every run's
  // cost, the references marked, one row per series.
  if (!opts.plot_png.empty()) {
    io::XYChart err;
    err.title = "error against the series' most refined run (references have none: see below)";
    err.x_label = "cost of the run: one core's time, settling and shaking (s)";
    err.y_label = "error (1)";
    err.log_x = err.log_y = true;
    io::XYChart cost;
    cost.title = "cost of every run (filled diamond: the series' reference)";
    cost.x_label = err.x_label;
    cost.key = io::KeyPlace::none;
    cost.log_x = true;
    const std::vector<std::string> series_names{"dt", "grains", "width"};
    double c0 = INFINITY, c1 = -INFINITY;
    for (std::size_t k = 0; k < series_names.size(); ++k) {
      const std::string& series = series_names[k];
      const int look = static_cast<int>(k);
      auto t = io::make_series(series + ": |t_50 / ref - 1|", {}, {}, io::SeriesStyle::linespoints, look);
      t.point_type = 7;
      auto h = io::make_series(series + ": |h/h_iso - ref|", {}, {}, io::SeriesStyle::linespoints, look);
      h.point_type = 5;
      h.dashed = true;
      auto runs = io::make_series(series + " runs", {}, {}, io::SeriesStyle::points, look);
      runs.point_type = 6;
      auto refs = io::make_series(series + " reference", {}, {}, io::SeriesStyle::points, look);
      refs.point_type = 13;
      const double row = static_cast<double>(series_names.size() - k);
      cost.y_categories.push_back({row, series});
      for (std::size_t i = 0; i < variants.size(); ++i) {
        if (variants[i].series != series || outcomes[i].status != "ok") continue;
        const bool is_ref = ref.count(series) && ref.at(series) == i;
        // A run without the measure (no settlement, no final depth) is left out, not drawn as 100 %.
        if (!is_ref && std::isfinite(rows[i].t50_err)) t.x.push_back(outcomes[i].cpu_s), t.y.push_back(rows[i].t50_err);
        if (!is_ref && std::isfinite(rows[i].h_err)) h.x.push_back(outcomes[i].cpu_s), h.y.push_back(rows[i].h_err);
        (is_ref ? refs : runs).x.push_back(outcomes[i].cpu_s);
        (is_ref ? refs : runs).y.push_back(row);
        const auto& sc = variants[i].scene;
        const std::string what = series == "dt"       ? fmt(sc.dt(), 3) + " s"
                                 : series == "grains" ? std::to_string(sc.count) + " grains"
                                                      : fmt(sc.box_width, 3) + " m, " + std::to_string(sc.count);
        cost.labels.push_back({what, outcomes[i].cpu_s, row + 0.22});
        c0 = std::min(c0, outcomes[i].cpu_s), c1 = std::max(c1, outcomes[i].cpu_s);
      }
      err.series.push_back(std::move(t));
      err.series.push_back(std::move(h));
      if (!runs.x.empty()) cost.series.push_back(std::move(runs));
      if (!refs.x.empty()) cost.series.push_back(std::move(refs));
    }
    if (c0 <= c1) err.x_range = cost.x_range = std::pair{c0 / 1.6, c1 * 1.6};
    io::Figure figure{title, {err}, 1, 900, 480};
    if (!cost.series.empty()) figure.panels.push_back(std::move(cost));
    io::plot_figure(opts.plot_png, figure);
  }
  out << "dem-cost     " << loaded.source << " (runs in " << dir.string() << ")\n";
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const auto& o = outcomes[i];
    out << "  " << variants[i].series << "  " << variants[i].name << "  ";
    if (o.status != "ok") {
      out << o.status << (o.why.empty() ? "" : ": " + o.why) << "\n";
      continue;
    }
    out << o.regime << ", cpu " << fmt(o.cpu_s, 3) << " s, t_50 "
        << (std::isfinite(o.t_50) ? fmt(o.t_50, 3) + " s" : "none") << ", t_half "
        << (std::isfinite(o.t_half) ? fmt(o.t_half, 3) + " s" : "none") << ", h/h_iso " << fmt(o.h_over_iso, 3);
    std::vector<std::string> against;  // against the series' reference
    if (std::isfinite(rows[i].t50_err)) against.push_back("t_50 off by " + fmt(100 * rows[i].t50_err, 2) + " %");
    if (std::isfinite(rows[i].t_err)) against.push_back("t_half off by " + fmt(100 * rows[i].t_err, 2) + " %");
    if (std::isfinite(rows[i].h_err)) against.push_back("h/h_iso off by " + fmt(rows[i].h_err, 2));
    if (!rows[i].regime_same) against.push_back("regime differs");
    std::string text;
    for (const auto& a : against) text += (text.empty() ? "" : ", ") + a;
    out << (text.empty() ? "" : "  (" + text + ")") << "\n";
  }
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) out << "wrote        " << *path << "\n";
  return 0;
}

}  // namespace liquefy::cli
