// `liquefy chart dem-cost SCENE`: which DEM scene is enough. One H.L. shaking run at a few
// time steps, grain counts and box widths around the scene's own, each analysed like a
// measured run (regime, t_half, the time to half the final settlement, final depth over
// isostasy) and charted against its cost; each series' reference is its most refined point.
// With --seeds N every point is run on N packed beds and reported as their mean, its error
// against the reference with a standard error from the seed-to-seed scatter: one realization
// measures nothing finer than its chaos. Runs are kept in --runs DIR (one CSV each, written
// atomically), so an interrupted chart resumes and a finished one is redrawn without running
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

// One run of the chart: which series and point it belongs to, its seed, and the scene it runs.
struct Variant {
  std::string series;  // dt | grains | width
  std::string point;   // the setting, seed aside: dt<dt>_n<count>_w<width>
  std::string name;    // file stem: the point, with _s<seed> when the chart has several seeds
  dem::DemScene scene;
  bool shares_base_bed = false;  // dt variants shake the base scene's bed of their seed: only dt differs
  std::string refused;           // why the scene cannot run (dt past the stability limit)
};

std::string variant_name(const dem::DemScene& s) {
  return "dt" + fmt(s.dt(), 3) + "_n" + std::to_string(s.count) + "_w" + fmt(s.box_width, 4);
}

// Every point once per seed, the seeds of a point next to each other.
std::vector<Variant> plan_variants(const dem::DemScene& base, const std::vector<double>& dts,
                                   const std::vector<double>& grains, const std::vector<double>& widths, int seeds) {
  std::vector<Variant> out;
  auto add = [&](const std::string& series, dem::DemScene s, bool shared) {
    for (int k = 0; k < seeds; ++k) {
      dem::DemScene sk = s;
      sk.seed = base.seed + static_cast<std::uint64_t>(k);
      const std::string point = variant_name(sk);
      Variant v{series, point, seeds > 1 ? point + "_s" + std::to_string(sk.seed) : point, sk, shared, ""};
      if (auto ps = sk.problems(); !ps.empty()) v.refused = ps.front().str();
      out.push_back(std::move(v));
    }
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

// Mean and sample standard deviation of the finite values; sd NaN below two values.
struct Stat {
  int n = 0;
  double mean = NAN, sd = NAN;
  // The variance of the mean (sd^2 / n); NaN below two values.
  double var_of_mean() const { return n > 1 ? sd * sd / n : NAN; }
};
Stat stat_of(const std::vector<double>& xs) {
  Stat st;
  double sum = 0.0;
  for (double x : xs)
    if (std::isfinite(x)) sum += x, ++st.n;
  if (st.n == 0) return st;
  st.mean = sum / st.n;
  if (st.n < 2) return st;
  double ss = 0.0;
  for (double x : xs)
    if (std::isfinite(x)) ss += (x - st.mean) * (x - st.mean);
  st.sd = std::sqrt(ss / (st.n - 1));
  return st;
}

// One point of the chart over its seeds: the statistics are over the seeds that ran and came
// to rest ("ok"); a point is ok when all did, partial when some did (measured, never a
// reference), else the first other seed's status.
struct PointOutcome {
  std::string series, point;
  const Variant* first = nullptr;  // its first seed's variant (the scene, seed aside)
  int seeds = 0, seeds_ok = 0;
  std::string status, regime, why;
  Stat cpu, wall, steps, t_half, t_50, h;
};

PointOutcome aggregate(const std::vector<const Variant*>& vs, const std::vector<const Outcome*>& os) {
  PointOutcome p;
  p.series = vs.front()->series, p.point = vs.front()->point, p.first = vs.front();
  p.seeds = static_cast<int>(vs.size());
  std::vector<double> cpu, wall, steps, t_half, t_50, h;
  std::vector<std::string> regimes, notes;
  std::string other;  // the first status that is not ok
  for (std::size_t k = 0; k < os.size(); ++k) {
    const Outcome& o = *os[k];
    const std::string who = p.seeds > 1 ? "seed " + std::to_string(vs[k]->scene.seed) + ": " : "";
    if (o.status != "ok") {
      if (other.empty()) other = o.status;
      // One seed: the note is the run's own, as its status already says what happened.
      notes.push_back(p.seeds > 1 ? who + o.status + (o.why.empty() ? "" : ": " + o.why) : o.why);
      continue;
    }
    ++p.seeds_ok;
    cpu.push_back(o.cpu_s), wall.push_back(o.wall_s), steps.push_back(o.particle_steps);
    t_half.push_back(o.t_half), t_50.push_back(o.t_50), h.push_back(o.h_over_iso);
    regimes.push_back(o.regime);
    if (p.seeds == 1 && !o.why.empty()) notes.push_back(o.why);
  }
  p.cpu = stat_of(cpu), p.wall = stat_of(wall), p.steps = stat_of(steps);
  p.t_half = stat_of(t_half), p.t_50 = stat_of(t_50), p.h = stat_of(h);
  p.status = p.seeds_ok == p.seeds ? "ok" : p.seeds_ok > 0 ? "partial" : other;
  if (!regimes.empty()) {
    const bool same = std::all_of(regimes.begin(), regimes.end(), [&](const auto& r) { return r == regimes[0]; });
    p.regime = same ? regimes[0] : "mixed";
    if (!same) {
      std::string list;
      for (const auto& r : regimes) list += (list.empty() ? "" : ", ") + r;
      notes.push_back("regimes over the seeds: " + list);
    }
  }
  for (const auto& [name, st] : {std::pair{"t_half", &p.t_half}, {"t_50", &p.t_50}})
    if (p.seeds > 1 && p.seeds_ok > 0 && st->n < p.seeds_ok)
      notes.push_back(st->n == 0 ? "no seed has a " + std::string(name)
                                 : std::string(name) + " in " + std::to_string(st->n) + " of " +
                                       std::to_string(p.seeds_ok) + " seeds (the mean is over those)");
  for (const auto& n : notes) p.why += (p.why.empty() ? "" : "; ") + n;
  return p;
}

// |x / ref - 1| of two means, and its standard error from both means' seed scatter (first
// order: the two relative variances add; the seeds of a point and of its reference are
// treated as independent, which overstates the error of the dt series' paired beds). NaN
// where either is missing or below two seeds.
struct Error {
  double value = NAN, se = NAN;
};
Error relative(const Stat& x, const Stat& ref) {
  if (!std::isfinite(x.mean) || !std::isfinite(ref.mean) || ref.mean == 0) return {};
  const double q = x.mean / ref.mean;
  const double rel_var =
      (x.mean != 0 ? x.var_of_mean() / (x.mean * x.mean) : NAN) + ref.var_of_mean() / (ref.mean * ref.mean);
  return {std::abs(q - 1.0), std::abs(q) * std::sqrt(rel_var)};
}
Error absolute(const Stat& x, const Stat& ref) {
  if (!std::isfinite(x.mean) || !std::isfinite(ref.mean)) return {};
  return {std::abs(x.mean - ref.mean), std::sqrt(x.var_of_mean() + ref.var_of_mean())};
}

}  // namespace

std::vector<ConfigProblem> DemCostOptions::problems() const {
  std::vector<ConfigProblem> out;
  if (!(gamma > 0 && gamma <= 20)) out.push_back({"", "--gamma", "= " + fmt(gamma) + " violates 0 < gamma <= 20"});
  if (seeds < 1 || seeds > 64)
    out.push_back({"", "--seeds", "= " + std::to_string(seeds) + " violates 1 <= seeds <= 64"});
  if (runs_dir.empty()) out.push_back({"", "--runs", "is required: the directory that keeps the chart's DEM runs"});
  if (jobs < 0 || jobs > 256) out.push_back({"", "--jobs", "= " + std::to_string(jobs) + " violates 0 <= jobs <= 256"});
  return out;
}

std::vector<std::string> DemCostOptions::given_flags() const {
  std::vector<std::string> out;
  for (const auto& [flag, given] : {std::pair{"--dt", !dt.empty()},
                                    {"--grains", !grains.empty()},
                                    {"--width", !width.empty()},
                                    {"--runs", !runs_dir.empty()},
                                    {"--frequency", frequency.has_value()},
                                    {"--duration", duration.has_value()},
                                    {"--seeds", seeds != 1}})
    if (given) out.push_back(flag);
  return out;
}

int run_dem_cost(const ChartCommandOptions& opts, std::ostream& out) {
  const DemCostOptions& d = opts.dem_cost;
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
  // Default axes: half and 1.5 times the scene's step (the stability limit is near 1.6 dt on
  // the bundled scenes), a quarter and half the grains, half the box width.
  const auto dts = grid("--dt", d.dt, 1e-9, 1e-3, {dt0 / 2, dt0, 1.5 * dt0});
  const auto grains = grid("--grains", d.grains, 10, 1e6,
                           {std::round(base.count / 4.0), std::round(base.count / 2.0), double(base.count)});
  const auto widths = grid("--width", d.width, 1e-3, 100, {base.box_width / 2, base.box_width});
  const double frequency = d.frequency.value_or(sh ? sh->frequency : 0.0);
  const double duration = d.duration.value_or(sh ? sh->duration.value_or(0.0) : 0.0);
  if (!(frequency > 0 && frequency <= 1e4))
    problems.push_back({"", "--frequency", "is required (Hz, 0 < f <= 1e4): give it or [shaking] frequency"});
  if (!(duration > 0 && duration <= 1e4))
    problems.push_back({"", "--duration", "is required (s, 0 < duration <= 1e4): give it or [shaking] duration"});
  const auto own = d.problems();
  problems.insert(problems.end(), own.begin(), own.end());
  if (!problems.empty()) throw ConfigError(std::move(problems));

  const double omega = 2 * pi * frequency;
  const dem::ShakeSpec shake{d.gamma * standard_gravity / (omega * omega), frequency, duration};
  const auto variants = plan_variants(base, dts, grains, widths, d.seeds);
  const fs::path dir = d.runs_dir;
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
  const int jobs = d.jobs > 0 ? d.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::cerr << "liquefy: dem-cost of " << variants.size() / d.seeds << " points x " << d.seeds
            << " seed(s) at Gamma = " << fmt(d.gamma, 3) << ", " << fmt(frequency, 3) << " Hz, " << fmt(duration, 3)
            << " s: " << todo.size() << " to run, " << jobs << " side by side\n";

  // Below 1000 grains a step is too short to share between threads (as `dem` and `sweep`).
  auto pack_threads = [&](const dem::DemScene& s) { return s.count < 1000 ? 1 : jobs; };
  // Runs side by side, one thread each (runs of a few thousand grains share cores badly).
  ProgressBar bar(!d.no_progress);
  std::mutex m;
  std::map<std::uint64_t, dem::Bed> base_beds;  // by seed: the dt series shakes these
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
      auto charge = [&] {
        bed_cpu = thread_cpu_s() - c0;
        bed_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      };
      if (!v.shares_base_bed) {
        auto b = cached_or_packed_bed(v.scene, d.bed_cache, pack_threads(v.scene), {});
        charge();
        return b;
      }
      auto it = base_beds.find(v.scene.seed);
      if (it == base_beds.end()) {
        dem::DemScene b = base;
        b.seed = v.scene.seed;
        it = base_beds.emplace(v.scene.seed, cached_or_packed_bed(b, d.bed_cache, pack_threads(b), {})).first;
      }
      charge();
      return it->second;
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

  // Every run's outcome from its file; then each point over its seeds (next to each other in
  // the plan), and each series against its most refined point.
  std::vector<Outcome> outcomes;
  for (const auto& v : variants) {
    Outcome o;
    if (!v.refused.empty())
      o.status = "refused", o.why = v.refused;
    else
      o = read_outcome((dir / (v.name + ".csv")).string(), key_of(v));
    outcomes.push_back(o);
  }
  std::vector<PointOutcome> points;
  for (std::size_t i = 0; i < variants.size(); i += static_cast<std::size_t>(d.seeds)) {
    std::vector<const Variant*> vs;
    std::vector<const Outcome*> os;
    for (std::size_t k = i; k < i + static_cast<std::size_t>(d.seeds); ++k)
      vs.push_back(&variants[k]), os.push_back(&outcomes[k]);
    points.push_back(aggregate(vs, os));
  }
  auto refinement = [](const PointOutcome& p) {
    const auto& sc = p.first->scene;
    return p.series == "dt" ? -sc.dt() : p.series == "grains" ? double(sc.count) : sc.box_width;
  };
  std::map<std::string, std::size_t> ref;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].status != "ok") continue;
    const auto it = ref.find(points[i].series);
    if (it == ref.end() || refinement(points[i]) > refinement(points[it->second])) ref[points[i].series] = i;
  }
  struct Row {
    Error t_half, t_50, h;
    bool regime_same = false;
  };
  std::vector<Row> rows(points.size());
  auto measured = [&](const PointOutcome& p) { return p.status == "ok" || p.status == "partial"; };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto it = ref.find(points[i].series);
    if (it == ref.end() || !measured(points[i])) continue;
    const auto& r = points[it->second];
    rows[i] = {relative(points[i].t_half, r.t_half), relative(points[i].t_50, r.t_50), absolute(points[i].h, r.h),
               points[i].regime == r.regime};
    if (it->second == i) rows[i].t_half.se = rows[i].t_50.se = rows[i].h.se = NAN;  // the reference itself
  }

  const std::string seeds_text = d.seeds > 1 ? ", " + std::to_string(d.seeds) + " seeds per point" : "";
  const std::string title = loaded.source + ": DEM accuracy against cost, Gamma " + fmt(d.gamma, 3) + " at " +
                            fmt(frequency, 3) + " Hz for " + fmt(duration, 3) + " s" + seeds_text;
  auto num = [](double x) { return std::isfinite(x) ? fmt(x, 8) : std::string(); };
  if (!opts.out_csv.empty())
    io::write_atomically(opts.out_csv, [&](std::ostream& os) {
      os << "# liquefy " << LIQUEFY_VERSION << " chart dem-cost\n# " << title
         << "; reference: each series' most refined point whose seeds all came to rest\n";
      os << "# units: dt_s (s), box_width_m (m), cpu_s one core's time for one run, settling and shaking, packing "
            "excluded (s), wall_s its wall time (s), t_half_s the paper's half-life (s), t_50_s time to half the final "
            "settlement (s), h_final_over_iso (1), *_sd the sample standard deviation over the seeds (same unit), "
            "*_rel_err |x / x_ref - 1| of the means (1), h_final_over_iso_err |h/h_iso - ref| (1), *_err_se the "
            "error's standard error from the seeds' scatter (same unit; t_50 and h only); values are means over the "
            "seeds that came to rest (seeds_ok); empty: not available\n";
      os << "series,run,dt_s,grains,box_width_m,seeds,seeds_ok,status,regime,cpu_s,wall_s,particle_steps,t_half_s,"
            "t_50_s,t_50_sd_s,h_final_over_iso,h_final_over_iso_sd,t_half_rel_err,t_50_rel_err,t_50_rel_err_se,"
            "h_final_over_iso_err,h_final_over_iso_err_se,regime_as_reference,note\n";
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& p = points[i];
        const auto& sc = p.first->scene;
        os << p.series << ',' << p.point << ',' << fmt(sc.dt(), 6) << ',' << sc.count << ',' << fmt(sc.box_width, 6)
           << ',' << p.seeds << ',' << p.seeds_ok << ',' << p.status << ',' << p.regime << ',' << num(p.cpu.mean) << ','
           << num(p.wall.mean) << ',' << num(p.steps.mean) << ',' << num(p.t_half.mean) << ',' << num(p.t_50.mean)
           << ',' << num(p.t_50.sd) << ',' << num(p.h.mean) << ',' << num(p.h.sd) << ',' << num(rows[i].t_half.value)
           << ',' << num(rows[i].t_50.value) << ',' << num(rows[i].t_50.se) << ',' << num(rows[i].h.value) << ','
           << num(rows[i].h.se) << ','
           << (measured(p) && ref.count(p.series) ? (rows[i].regime_same ? "true" : "false") : "") << ','
           << quoted(p.why) << '\n';
      }
    });
  // Two panels: each point's error against its cost, with its standard error over the seeds
  // as a bar (a reference has no error, so it is not drawn: drawing it at a made-up floor made
  // every line plunge), and every point's cost, the references marked, one row per series.
  if (!opts.plot_png.empty()) {
    io::XYChart err;
    err.title = d.seeds > 1 ? "error of the mean against the series' most refined point, bars: +-1 standard error "
                              "over the seeds (references: see below)"
                            : "error against the series' most refined run, one seed (references have none: see below)";
    err.x_label = "cost of one run: one core's time, settling and shaking (s)";
    err.y_label = "error (1)";
    err.log_x = true;
    io::XYChart cost;
    cost.title = "cost of every point (filled diamond: the series' reference)";
    cost.x_label = err.x_label;
    cost.key = io::KeyPlace::none;
    cost.log_x = true;
    const std::vector<std::string> series_names{"dt", "grains", "width"};
    double c0 = INFINITY, c1 = -INFINITY, e1 = 0.0;
    for (std::size_t k = 0; k < series_names.size(); ++k) {
      const std::string& series = series_names[k];
      const int look = static_cast<int>(k);
      auto t = io::make_series(series + ": |t_50 / ref - 1|", {}, {}, io::SeriesStyle::linespoints, look);
      t.point_type = 7;
      auto h = io::make_series(series + ": |h/h_iso - ref|", {}, {}, io::SeriesStyle::linespoints, look);
      h.point_type = 5;
      h.dashed = true;
      auto runs = io::make_series(series + " points", {}, {}, io::SeriesStyle::points, look);
      runs.point_type = 6;
      auto refs = io::make_series(series + " reference", {}, {}, io::SeriesStyle::points, look);
      refs.point_type = 13;
      std::vector<io::XYSeries> bars;  // one untitled segment per error with a standard error
      auto bar_of = [&](double x, const Error& e, bool dashed) {
        if (!std::isfinite(e.se)) return;
        auto b =
            io::make_series("", {x, x}, {std::max(0.0, e.value - e.se), e.value + e.se}, io::SeriesStyle::line, look);
        b.dashed = dashed;
        e1 = std::max(e1, e.value + e.se);
        bars.push_back(std::move(b));
      };
      const double row = static_cast<double>(series_names.size() - k);
      int labelled = 0;  // points of this series labelled so far
      cost.y_categories.push_back({row, series});
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& p = points[i];
        if (p.series != series || !measured(p)) continue;
        const bool is_ref = ref.count(series) && ref.at(series) == i;
        const double x = p.cpu.mean;
        // A point without the measure (no settlement, no final depth) is left out, not drawn as 100 %.
        // The two measures of a point sit 3 % either side of its cost (on the log axis), so
        // that their bars do not overlap.
        if (!is_ref && std::isfinite(rows[i].t_50.value)) {
          t.x.push_back(x / 1.03), t.y.push_back(rows[i].t_50.value), e1 = std::max(e1, rows[i].t_50.value);
          bar_of(x / 1.03, rows[i].t_50, false);
        }
        if (!is_ref && std::isfinite(rows[i].h.value)) {
          h.x.push_back(x * 1.03), h.y.push_back(rows[i].h.value), e1 = std::max(e1, rows[i].h.value);
          bar_of(x * 1.03, rows[i].h, true);
        }
        (is_ref ? refs : runs).x.push_back(x);
        (is_ref ? refs : runs).y.push_back(row);
        const auto& sc = p.first->scene;
        const std::string what = series == "dt"       ? fmt(sc.dt(), 3) + " s"
                                 : series == "grains" ? std::to_string(sc.count) + " grains"
                                                      : fmt(sc.box_width, 3) + " m, " + std::to_string(sc.count);
        // Above and below the row in turn: neighbours on the cost axis (1e-6 and 1.5e-6 s cost
        // about the same) would print over each other.
        cost.labels.push_back({what, x, row + (labelled++ % 2 == 0 ? 0.22 : -0.3)});
        c0 = std::min(c0, x), c1 = std::max(c1, x);
      }
      err.series.push_back(std::move(t));
      err.series.push_back(std::move(h));
      for (auto& b : bars) err.series.push_back(std::move(b));
      if (!runs.x.empty()) cost.series.push_back(std::move(runs));
      if (!refs.x.empty()) cost.series.push_back(std::move(refs));
    }
    if (c0 <= c1) err.x_range = cost.x_range = std::pair{c0 / 1.6, c1 * 1.6};
    if (e1 > 0) err.y_range = std::pair{0.0, 1.1 * e1};
    io::Figure figure{title, {err}, 1, 900, 480};
    if (!cost.series.empty()) figure.panels.push_back(std::move(cost));
    io::plot_figure(opts.plot_png, figure);
  }
  out << "dem-cost     " << loaded.source << " (runs in " << dir.string() << ")\n";
  // "0.81 s", or "0.81 +- 0.2 s (sd, 3 seeds)"
  auto value = [&](const Stat& st, int digits, const std::string& unit) {
    if (!std::isfinite(st.mean)) return std::string("none");
    return fmt(st.mean, digits) + unit + (std::isfinite(st.sd) ? " (sd " + fmt(st.sd, 2) + unit + ")" : "");
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    out << "  " << p.series << "  " << p.point << "  ";
    if (d.seeds > 1) out << p.seeds_ok << "/" << p.seeds << " seeds  ";
    if (!measured(p)) {
      out << p.status << (p.why.empty() ? "" : ": " + p.why) << "\n";
      continue;
    }
    out << p.regime << (p.status == "partial" ? " (partial)" : "") << ", cpu " << fmt(p.cpu.mean, 3) << " s, t_50 "
        << value(p.t_50, 3, " s") << ", t_half " << value(p.t_half, 3, " s") << ", h/h_iso " << value(p.h, 3, "");
    if (ref.count(p.series) && ref.at(p.series) == i) {
      out << "  (the series' reference)\n";
      continue;
    }
    std::vector<std::string> against;  // against the series' reference
    // "off by 12 %", or "off by 12 +- 15 % (not resolved)": within two standard errors of none
    auto off = [&](const char* what, const Error& e, double scale, const std::string& unit) {
      if (!std::isfinite(e.value)) return;
      std::string text = std::string(what) + " off by " + fmt(scale * e.value, 2);
      if (std::isfinite(e.se))
        text += " +- " + fmt(scale * e.se, 2) + unit + (e.value > 2 * e.se ? "" : " (not resolved)");
      else  // with seeds, a missing standard error is a figure from one seed: no scatter to judge it by
        text += unit + (d.seeds > 1 ? " (one seed has it: not resolved)" : "");
      against.push_back(text);
    };
    off("t_50", rows[i].t_50, 100, " %");
    off("t_half", rows[i].t_half, 100, " %");
    off("h/h_iso", rows[i].h, 1, "");
    if (ref.count(p.series) && !rows[i].regime_same) against.push_back("regime differs");
    std::string text;
    for (const auto& a : against) text += (text.empty() ? "" : ", ") + a;
    if (p.seeds > 1 && !p.why.empty()) text += (text.empty() ? "" : "; ") + p.why;
    out << (text.empty() ? "" : "  (" + text + ")") << "\n";
  }
  for (const auto* path : {&opts.out_csv, &opts.plot_png})
    if (!path->empty()) out << "wrote        " << *path << "\n";
  return 0;
}

}  // namespace liquefy::cli
