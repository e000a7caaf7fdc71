// A sweep of DEM runs over a grid of shakings (Gamma or amplitude x frequency, saturated
// and/or dry): the plan, the run names, the shard a scheduler's job array takes, and the
// index file that lists the finished runs. Each finished run's CSV carries its own index row
// (`# index: ...`), so the index is rebuilt from the directory: shards that share it merge,
// and a killed sweep loses nothing it finished.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/run_header.hpp"
#include "liquefy/dem/run.hpp"

namespace liquefy::io {

// A list of values for a grid flag: "0.1", "7,12,18", "0.005:0.8:log12" (12 values from 0.005
// to 0.8, evenly spaced in log), "1:4:lin4". Every value must lie in [lo, hi]. Throws
// ConfigError naming `flag` and the allowed form or range.
std::vector<double> parse_grid(const std::string& flag, const std::string& spec, double lo, double hi);

// --shard I/N: run every N-th run starting with the I-th (1 <= I <= N), for job arrays
// (Slurm: --array=1-N with --shard $SLURM_ARRAY_TASK_ID/N).
struct Shard {
  int index = 1, count = 1;
};
Shard parse_shard(const std::string& spec);

struct SweepPoint {
  std::string name;  // file stem: sat_g0.1_f12, dry_a0.0005_f7; with seeds sat_g0.1_f12_s3
  bool saturated = true;
  dem::ShakeSpec shake;
  double gamma = 0.0;  // 1, A w^2 / g
  // The realization's packing seed (replaces the scene's [dem] seed); none: the scene's, and
  // the name as without seeds.
  std::optional<std::uint64_t> seed;
  // Under a record (sweep --motion): which, as the run's header and index row say; shake.record
  // is its wall motion, shake.amplitude and frequency its equivalent sine.
  std::optional<analysis::RunMotion> motion;
};

// --seeds N: N realizations per grid point, whole N in [1, max_seeds]. Throws ConfigError
// naming --seeds and the range.
inline constexpr int max_seeds = 1000;
int parse_seeds(const std::string& spec);

// The grid in a stable order (medium, then frequency, then Gamma or amplitude); with
// `by_gamma` the values are Gamma (1), else amplitudes (m).
std::vector<SweepPoint> plan_sweep(const std::vector<double>& values, bool by_gamma,
                                   const std::vector<double>& frequencies, const std::vector<bool>& saturated,
                                   double duration);
// Each point once per seed first_seed, first_seed + 1, ..., first_seed + count - 1, the seeds
// of a point next to each other; the names get `_s<seed>`.
std::vector<SweepPoint> with_seeds(const std::vector<SweepPoint>& plan, std::uint64_t first_seed, int count);
// Every shard.count-th run of the plan (after with_seeds: of the (point, seed) pairs).
std::vector<SweepPoint> select_shard(const std::vector<SweepPoint>& plan, const Shard& shard);

// What makes runs comparable: the packed bed and everything else of the DEM scene that a
// run reads, and the duration. A finished run with another key is not this sweep's.
std::uint64_t sweep_key(const dem::DemScene& scene, double duration);
// The same for one run's shaking: under a record its samples' hash too (another record or
// scale makes another run); a sine's is sweep_key(scene, duration).
std::uint64_t sweep_key(const dem::DemScene& scene, const dem::ShakeSpec& shake);

// The index columns (units in the names) and one run's row.
inline constexpr const char* index_columns =
    "run,file,saturated,gamma,amplitude_m,frequency_Hz,pgv_m_s,duration_s,status,regime,chi_final,h_final_over_iso,"
    "accel_sd_m_s2,dt_s,particle_steps,wall_s,seed,motion_file,motion_fnv1a64,motion_factor,motion_arias_m_s,"
    "motion_d5_95_s";
// The columns before `seed` was added: rows of runs made then are read with the seed taken
// from their CSV's `# seed:` line.
inline constexpr int index_columns_without_seed = 16;
// The columns before the motion columns (empty for a sine run): rows of runs made then get
// empty motion cells.
inline constexpr int index_columns_without_motion = 17;
struct IndexRow {
  std::string run, file;
  bool saturated = true;
  double gamma = 0, amplitude = 0, frequency = 0, pgv = 0, duration = 0;
  // done | unstable | unrested (not at rest before shaking, --allow-unrested); csv() writes a
  // done run shorter than one shaking period as too_short, its regime too_short as well.
  std::string status;
  std::string regime;
  double chi_final = 0;
  std::optional<double> h_final_over_iso;
  double accel_sd = 0, dt = 0;
  long particle_steps = 0;
  double wall_s = 0;
  std::uint64_t seed = 1;                     // the packing seed of the run's bed
  std::optional<analysis::RunMotion> motion;  // a run under a record
  [[nodiscard]] std::string csv() const;
};

// What a run's CSV says about itself: its index row and sweep key, if it has them.
struct RunFileInfo {
  std::optional<std::string> index_row;
  std::optional<std::uint64_t> key;
  std::optional<std::uint64_t> seed;  // `# seed: N`
};
RunFileInfo read_run_file_info(const std::string& csv_path);

// index.csv in `dir` from the `# index:` rows of every run CSV there, sorted by run name;
// returns the number of rows. Written atomically. A row of a run made before the seed column
// gets the seed of the run's `# seed:` line; one from before the motion columns, empty ones.
int write_sweep_index(const std::string& dir, const std::string& scene_source);

}  // namespace liquefy::io
