// `liquefy sweep SCENE`: DEM runs over a grid of shakings, side by side on the machine's
// cores, one CSV per run plus index.csv. Resumable: finished runs (their CSV exists, written
// atomically) are skipped, an interrupted run continues from its checkpoint. --shard I/N
// takes every N-th run, for a scheduler's job array over several machines.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "dem_job.hpp"
#include "interrupt.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/io/dem_shaking.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/sweep.hpp"
#include "progress.hpp"
#include "sweep_sbatch.hpp"
#include "worker_pool.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

void setup_sweep(CLI::App& app, SweepCommandOptions& o) {
  auto* cmd = app.add_subcommand("sweep", "run the DEM over a grid of shakings (resumable, parallel, shardable)");
  add_scene_args(*cmd, o.scene);
  cmd->add_option("--gamma", o.gamma, "Gamma = A w^2 / g values (1): 0.1 | 0.05,0.1 | 0.005:0.8:log12 | 0.1:0.3:lin5");
  cmd->add_option("--amplitude", o.amplitude, "amplitudes A (m), same forms, instead of --gamma");
  cmd->add_option("--frequency", o.frequency, "frequencies (Hz), same forms; default [shaking] frequency");
  cmd->add_option("--duration", o.duration, "shaking duration of every run (s); default [shaking] duration");
  cmd->add_option("--medium", o.medium, "saturated | dry | both (default saturated)");
  cmd->add_option("--out", o.out_dir, "directory of the runs' CSVs and index.csv (required)");
  cmd->add_option("--jobs", o.jobs, "runs side by side (default: the machine's cores)");
  cmd->add_option(
      "--seeds", o.seeds,
      "N (1..1000): N realizations per grid point, packed with seeds S, S+1, ..., S+N-1 where S is [dem] seed; "
      "run names get _s<seed>");
  cmd->add_option("--shard", o.shard,
                  "I/N: only every N-th run (with --seeds: (point, seed) pair), starting with the I-th (1 <= I <= N)");
  cmd->add_option("--checkpoint-every", o.checkpoint_every,
                  "wall-clock seconds between a run's checkpoints, default 60");
  cmd->add_option("--bed-cache", o.bed_cache,
                  "directory of cached packed beds (default $LIQUEFY_CACHE or ~/.cache/liquefy)");
  cmd->add_flag("--list", o.list, "print the runs this command would do (after --shard) and stop");
  cmd->add_flag("--no-progress", o.no_progress, "no progress bar even on a terminal");
  cmd->add_flag("--allow-unrested", o.allow_unrested,
                "shake runs whose intruder did not come to rest within dem.settle_time (status unrested in the "
                "index); without it such a run stops the sweep with exit 3");
  cmd->add_option("--motion", o.motions,
                  "a ground-motion record driving the walls instead of a sine (repeatable: one grid per record); "
                  "its duration is the default; scale it with --target-pga or --scale");
  cmd->add_option("--target-pga", o.target_pga,
                  "with --motion: PGA values (g) each record is scaled to, same forms as --gamma");
  cmd->add_option("--scale", o.scale, "with --motion: factors each record is multiplied by, instead of --target-pga");
  cmd->add_option(
      "--sbatch", o.sbatch,
      "N: print a Slurm job-array script (sbatch) of N tasks running this sweep, --shard I/N each, and stop");
}

namespace {

std::string key_hex(std::uint64_t k) { return hex16(k); }

// The grid and the run settings from the flags, every problem at once.
struct SweepPlan {
  std::vector<io::SweepPoint> runs;  // this shard's (with --seeds: one per (point, seed))
  std::size_t total = 0;             // the whole grid's
  int jobs = 1;
  double duration = 0;
};

// The grid points under records: each record at each scaling (none: as the scene's keys
// leave it), loaded as `dem --motion FILE --set shaking.target_pga=G` would, so a record is
// checked exactly as there. Names: sat_<record stem>_pga0.1 | _x2 | nothing.
std::vector<io::SweepPoint> record_points(const SweepCommandOptions& o, const std::vector<double>& values, bool by_pga,
                                          const std::vector<bool>& media, std::vector<ConfigProblem>& problems) {
  std::vector<io::SweepPoint> plan;
  std::vector<std::optional<double>> scalings(values.begin(), values.end());
  if (scalings.empty()) scalings.push_back(std::nullopt);
  for (const auto& file : o.motions)
    for (const auto& x : scalings) {
      SceneArgs args = o.scene;
      if (x) args.overrides.push_back(std::string(by_pga ? "shaking.target_pga=" : "shaking.scale=") + fmt(*x, 17));
      io::LoadedScene at;
      try {
        at = load(args, file);
      } catch (const ConfigError& e) {
        problems.insert(problems.end(), e.problems().begin(), e.problems().end());
        continue;
      }
      std::vector<ConfigProblem> mine;
      const dem::ShakeSpec shake =
          io::dem_shaking(at, {std::nullopt, std::nullopt, std::nullopt, o.duration}, "--", mine);
      if (!mine.empty()) {
        problems.insert(problems.end(), mine.begin(), mine.end());
        continue;
      }
      for (bool sat : media) {
        io::SweepPoint p;
        p.saturated = sat;
        p.shake = shake;
        p.motion = io::run_motion(*at.record);
        p.gamma = at.record->pga / standard_gravity;
        p.name = std::string(sat ? "sat_" : "dry_") + fs::path(file).stem().string() +
                 (x ? (by_pga ? "_pga" : "_x") + fmt(*x, 6) : std::string());
        plan.push_back(p);
      }
    }
  return plan;
}

SweepPlan plan_from(const SweepCommandOptions& o, const io::LoadedScene& loaded) {
  std::vector<ConfigProblem> problems;
  auto grid = [&](const std::string& flag, const std::string& spec, double lo, double hi) {
    try {
      return io::parse_grid(flag, spec, lo, hi);
    } catch (const ConfigError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
      return std::vector<double>{};
    }
  };
  const bool records = !o.motions.empty();
  if (!records)
    for (const auto& [flag, given] :
         {std::pair<const char*, bool>{"--target-pga", !o.target_pga.empty()}, {"--scale", !o.scale.empty()}})
      if (given) problems.push_back({"", flag, "applies to --motion runs only: give --motion FILE"});
  if (records)
    for (const auto& [flag, given] : {std::pair<const char*, bool>{"--gamma", !o.gamma.empty()},
                                      {"--amplitude", !o.amplitude.empty()},
                                      {"--frequency", !o.frequency.empty()}})
      if (given)
        problems.push_back(
            {"", flag,
             "does not apply to --motion runs (the records drive the walls): scale them with --target-pga or --scale"});
  const auto& sh = loaded.scene.shaking;
  const bool by_gamma = !o.gamma.empty();
  if (!records && o.gamma.empty() == o.amplitude.empty())
    problems.push_back({"", "--gamma", "or --amplitude: give exactly one grid"});
  if (records && !o.target_pga.empty() && !o.scale.empty())
    problems.push_back({"", "--target-pga", "and --scale both scale the records: give one"});
  // Gamma up to 20 and A up to 1 m: far past any liquefaction study, short of absurd.
  std::vector<double> values;
  if (records)
    values = !o.target_pga.empty() ? grid("--target-pga", o.target_pga, 1e-4, 20.0)
             : !o.scale.empty()    ? grid("--scale", o.scale, 1e-6, 1e6)
                                   : std::vector<double>{};
  else
    values = by_gamma ? grid("--gamma", o.gamma, 0.0, 20.0) : grid("--amplitude", o.amplitude, 0.0, 1.0);
  std::vector<double> freqs;
  if (!records) {  // records bring their own frequency content
    if (!o.frequency.empty())
      freqs = grid("--frequency", o.frequency, 1e-3, 1e4);
    else if (sh)
      freqs = {sh->frequency};
    else
      problems.push_back({"", "--frequency", "is required (Hz, 1e-3 .. 1e4): give it or [shaking] frequency"});
  }
  SweepPlan plan;
  plan.duration = o.duration.value_or(sh ? sh->duration.value_or(0.0) : 0.0);
  if (!records && !(plan.duration > 0 && plan.duration <= 1e7))
    problems.push_back({"", "--duration", "is required (s, 0 < duration <= 1e7): give it or [shaking] duration"});
  std::vector<bool> media;
  if (o.medium == "saturated")
    media = {true};
  else if (o.medium == "dry")
    media = {false};
  else if (o.medium == "both")
    media = {true, false};
  else
    problems.push_back({"", "--medium", "= '" + o.medium + "' is not one of saturated, dry, both"});
  if (o.out_dir.empty()) problems.push_back({"", "--out", "is required: the directory of the runs"});
  if (o.jobs < 0 || o.jobs > 256)
    problems.push_back({"", "--jobs", "= " + std::to_string(o.jobs) + " violates 0 <= jobs <= 256"});
  if (!(o.checkpoint_every > 0))
    problems.push_back({"", "--checkpoint-every", "= " + fmt(o.checkpoint_every) + " violates checkpoint_every > 0"});
  int seeds = 0;  // 0: no --seeds, the scene's seed and today's names
  if (o.seeds) {
    try {
      seeds = io::parse_seeds(*o.seeds);
    } catch (const ConfigError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  io::Shard shard;
  if (!o.shard.empty()) {
    try {
      shard = io::parse_shard(o.shard);
    } catch (const ConfigError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  if (!problems.empty()) throw ConfigError(std::move(problems));
  auto all = records ? record_points(o, values, !o.target_pga.empty(), media, problems)
                     : io::plan_sweep(values, by_gamma, freqs, media, plan.duration);
  if (!problems.empty()) throw ConfigError(std::move(problems));
  // The shard splits the (point, seed) pairs, so a job array covers the whole ensemble.
  if (seeds > 0) all = io::with_seeds(all, loaded.dem ? loaded.dem->seed : 1, seeds);
  plan.total = all.size();
  plan.runs = io::select_shard(all, shard);
  warn_if_oversubscribed("--jobs", o.jobs);
  plan.jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return plan;
}

bool seeds_given(const SweepPlan& plan) {
  return std::any_of(plan.runs.begin(), plan.runs.end(), [](const io::SweepPoint& p) { return p.seed.has_value(); });
}

// What the progress line shows: runs finished and the fraction of each running one.
// What each worker runs now, for the progress line: run name and fraction done.
struct Running {
  std::mutex m;
  std::vector<std::pair<std::string, double>> slots;
};

// --sbatch N: the job-array script of this (checked) sweep; the array does the sharding.
int print_sbatch(const SweepCommandOptions& o, std::size_t total, std::ostream& out) {
  std::vector<ConfigProblem> problems;
  if (!o.shard.empty()) problems.push_back({"", "--sbatch", "and --shard: the script gives each array task its shard"});
  if (o.list)
    problems.push_back({"", "--sbatch", "and --list: give one (the script takes --list: bash SCRIPT --list)"});
  if (*o.sbatch < 1 || static_cast<std::size_t>(*o.sbatch) > total)
    problems.push_back({"", "--sbatch",
                        "= " + std::to_string(*o.sbatch) + " violates 1 <= tasks <= " + std::to_string(total) +
                            " (the sweep's runs)"});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  out << sbatch_script(o, *o.sbatch, total, ec ? std::string("liquefy") : self.string());
  return 0;
}

}  // namespace

int run_sweep(const SweepCommandOptions& o, std::ostream& out) {
  // Under records, the scene as the first record makes it (its record keys need a record).
  const auto loaded = load(o.scene, o.motions.empty() ? std::string() : o.motions.front());
  if (!loaded.dem)
    throw ConfigError(loaded.source, "dem", "table is missing: the sweep needs [dem] (see models/paper_dem.toml)");
  const SweepPlan plan = plan_from(o, loaded);
  const dem::DemScene& base = *loaded.dem;
  if (o.sbatch) return print_sbatch(o, plan.total, out);

  if (o.list) {
    out << plan.runs.size() << " of " << plan.total << " runs (name, Gamma, A_m, f_Hz, PGV_m_s, duration_s, seed)\n";
    for (const auto& p : plan.runs)
      out << p.name << "  " << fmt(p.gamma, 4) << "  " << fmt(p.shake.amplitude, 4) << "  " << fmt(p.shake.frequency, 4)
          << "  " << fmt(p.shake.amplitude * 2 * pi * p.shake.frequency, 4) << "  " << fmt(p.shake.duration, 4) << "  "
          << p.seed.value_or(base.seed) << "\n";
    return 0;
  }

  // Finished runs are skipped; a CSV from another sweep is refused, never overwritten.
  const fs::path dir = o.out_dir;
  fs::create_directories(dir / "checkpoints");
  // A realization's scene: the base with its seed (the bed, its cache entry and the key follow).
  auto scene_of = [&](const io::SweepPoint& p) {
    dem::DemScene s = base;
    s.seed = p.seed.value_or(base.seed);
    s.saturated = p.saturated;
    return s;
  };
  auto key_of = [&](const io::SweepPoint& p) { return io::sweep_key(scene_of(p), p.shake); };
  std::vector<io::SweepPoint> todo;
  std::vector<ConfigProblem> foreign;
  for (const auto& p : plan.runs) {
    const std::uint64_t key = key_of(p);
    const fs::path csv = dir / (p.name + ".csv");
    if (!fs::exists(csv)) {
      todo.push_back(p);
      continue;
    }
    const auto info = io::read_run_file_info(csv.string());
    if (!info.key || *info.key != key || !info.index_row)
      foreign.push_back({csv.string(), "sweep.key",
                         "is not a run of this sweep (another scene, [dem] table, seed, duration or record: key " +
                             (info.key ? key_hex(*info.key) : std::string("none")) + ", this sweep " + key_hex(key) +
                             "): remove it or give another --out"});
    else {
      // Finished: a checkpoint left by a kill between the CSV's rename and its removal is stale.
      const std::string ckpt = (dir / "checkpoints" / (p.name + ".ckpt")).string();
      std::error_code ec;
      fs::remove(ckpt, ec);
      io::remove_stale_temporaries(ckpt);
      io::remove_stale_temporaries(csv.string());
    }
  }
  if (!foreign.empty()) throw ConfigError(std::move(foreign));

  const int workers = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(plan.jobs), std::max<std::size_t>(1, todo.size())));
  // Below 1000 grains a step is too short to share: one thread, as `liquefy dem` decides
  // (two threads spinning at a barrier on a loaded machine can be many times slower).
  const int threads = base.count < 1000 ? 1 : std::max(1, plan.jobs / workers);
  std::cerr << "liquefy: sweep of " << plan.runs.size() << " runs"
            << (plan.runs.size() < plan.total ? " (this shard of " + std::to_string(plan.total) + ")" : "") << ": "
            << plan.runs.size() - todo.size() << " already done, " << todo.size() << " to run, " << workers
            << " side by side, " << threads << " thread(s) each, dt = " << fmt(base.dt(), 4) << " s\n";
  // Named, so that a requeued scheduler task's log shows what it continued rather than redid.
  std::string resuming;
  for (const auto& p : todo)
    if (fs::exists(dir / "checkpoints" / (p.name + ".ckpt"))) resuming += (resuming.empty() ? "" : ", ") + p.name;
  if (!resuming.empty()) std::cerr << "liquefy: resuming from their checkpoints: " << resuming << "\n";

  ProgressBar bar(!o.no_progress && !o.scene.json);
  // One packed bed per seed for every run of that seed (packing uses all the threads), made
  // before the runs start; none for a seed whose runs all resume.
  std::map<std::uint64_t, dem::Bed> beds;
  std::mutex bed_mutex;
  auto bed_of = [&](std::uint64_t seed) -> dem::Bed {
    std::lock_guard lock(bed_mutex);
    auto at = beds.find(seed);
    if (at == beds.end()) {
      dem::DemScene s = base;
      s.seed = seed;
      const std::string tag = seeds_given(plan) ? " (seed " + std::to_string(seed) + ")" : std::string();
      at = beds.emplace(seed, cached_or_packed_bed(s, o.bed_cache, base.count < 1000 ? 1 : plan.jobs,
                                                   [&](const std::string& stage, double t, double, double f) {
                                                     bar.show(stage + tag, t, 0, f);
                                                   }))
               .first;
    }
    return at->second;
  };
  bool packed = false;
  for (const auto& p : todo)
    if (!fs::exists(dir / "checkpoints" / (p.name + ".ckpt"))) bed_of(p.seed.value_or(base.seed)), packed = true;
  if (packed) bar.done();

  Running running;
  running.slots.assign(static_cast<std::size_t>(workers), {"", 0.0});
  auto work = [&](std::size_t i, std::size_t slot) {
    const auto& p = todo[i];
    const dem::DemScene scene = scene_of(p);
    const std::uint64_t key = key_of(p);
    {
      std::lock_guard lock(running.m);
      running.slots[slot] = {p.name, 0.0};
    }
    DemJob job{loaded.source,
               &scene,
               p.shake,
               threads,
               (dir / (p.name + ".csv")).string(),
               "",
               "",
               (dir / "checkpoints" / (p.name + ".ckpt")).string(),
               0.05,
               o.checkpoint_every,
               {}};
    job.allow_unrested = o.allow_unrested;
    job.motion = p.motion;
    job.partial_on_interrupt = false;  // a run's CSV means finished: an interrupted one keeps its checkpoint only
    job.extra_header = [&](const DemJobResult& r) {
      io::IndexRow row;
      row.run = p.name;
      row.file = p.name + ".csv";
      row.saturated = p.saturated;
      row.gamma = r.summary.gamma;
      row.amplitude = p.shake.amplitude;
      row.frequency = p.shake.frequency;
      row.pgv = r.summary.pgv;
      row.duration = p.shake.duration;
      row.status = r.failure ? "unstable" : !r.summary.rest.rested ? "unrested" : "done";
      row.regime = physics::regime_names.name(r.cls.regime);
      row.chi_final = r.summary.chi_final;
      row.h_final_over_iso = r.summary.h_final_over_iso;
      row.accel_sd = r.cls.accel_sd;
      row.dt = r.summary.dt;
      row.particle_steps = r.summary.particle_steps;
      row.wall_s = r.wall_s;
      row.seed = scene.seed;
      row.motion = p.motion;
      return std::vector<std::string>{"sweep: key = " + key_hex(key), "index: " + row.csv()};
    };
    run_dem_job(
        job, [&] { return bed_of(scene.seed); },
        [&](const std::string&, double, double, double f) {
          std::lock_guard lock(running.m);
          running.slots[slot].second = f;
        });
    std::lock_guard lock(running.m);
    running.slots[slot] = {"", 0.0};
  };
  auto tick = [&](std::size_t finished) {
    double done = static_cast<double>(finished);
    std::string names;
    {
      std::lock_guard lock(running.m);
      for (const auto& [name, f] : running.slots)
        if (!name.empty()) done += f, names += "  " + name + " " + fmt(100 * f, 2) + " %";
    }
    const double frac = done / static_cast<double>(todo.size()), wall = bar.elapsed();
    bar.line("sweep " + std::to_string(finished) + "/" + std::to_string(todo.size()) + names + "  wall " +
             fmt(wall, 3) + " s" + (frac > 0.01 ? "  ETA " + fmt(wall * (1 - frac) / frac, 3) + " s" : ""));
  };
  // The index lists what finished, also when a run failed or the sweep was interrupted.
  try {
    run_pool(todo.size(), workers, work, tick);
  } catch (const Interrupted& e) {
    bar.done();
    const int indexed = io::write_sweep_index(dir.string(), loaded.source);
    throw Interrupted(e.signal(),
                      "sweep interrupted (" + signal_name(e.signal()) + "): " + std::to_string(indexed) +
                          " finished runs indexed in " + (dir / "index.csv").string() +
                          ", the runs in progress kept their checkpoints; rerun the same command to resume");
  } catch (...) {
    bar.done();
    io::write_sweep_index(dir.string(), loaded.source);
    throw;
  }
  bar.done();
  const int indexed = io::write_sweep_index(dir.string(), loaded.source);

  // The whole plan's outcome (earlier invocations and shards included), from the files.
  int unstable = 0, unrested = 0, done = 0;
  for (const auto& p : plan.runs) {
    const auto info = io::read_run_file_info((dir / (p.name + ".csv")).string());
    if (!info.index_row) continue;
    ++done;
    if (info.index_row->find(",unstable,") != std::string::npos) ++unstable;
    if (info.index_row->find(",unrested,") != std::string::npos) ++unrested;
  }
  if (o.scene.json) {
    io::JsonObject j;
    j.add("scene", loaded.source)
        .add("runs", static_cast<long>(plan.runs.size()))
        .add("ran_now", static_cast<long>(todo.size()))
        .add("finished", static_cast<long>(done))
        .add("unstable", static_cast<long>(unstable))
        .add("unrested", static_cast<long>(unrested))
        .add("index_rows", static_cast<long>(indexed))
        .add("index", (dir / "index.csv").string())
        .add("wall_s", bar.elapsed());
    out << j.str() << "\n";
  } else {
    out << "sweep        " << loaded.source << ": " << done << " of " << plan.runs.size() << " runs finished ("
        << todo.size() << " now, " << fmt(bar.elapsed(), 3) << " s wall), " << unstable << " unstable"
        << (unrested ? ", " + std::to_string(unrested) + " not at rest before shaking (status unrested)"
                     : std::string())
        << "\n"
        << "index        " << (dir / "index.csv").string() << " (" << indexed << " runs in the directory)\n";
  }
  if (unstable > 0)
    throw NumericalError(
        "dem", "sweep", "unstable",
        std::to_string(unstable) + " run(s) became unstable: see the status column of " + (dir / "index.csv").string());
  return 0;
}

}  // namespace liquefy::cli
