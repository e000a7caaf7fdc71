// The header of a measured run (a `liquefy dem` trajectory CSV, or an experiment's file that
// uses the same keys), typed: what the run was made with (shaking, bed, intruder, rest,
// steps, seed, run key) and, for runs written since it existed, the whole effective scene.
// Pure data: io writes and reads it (io/run_header.hpp, the format's one owner); analysis and
// fit take it from here. SI units throughout; every field is absent when its key was not in
// the file, and the reader has already checked each present value's type and range.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/core/error.hpp"

namespace liquefy::analysis {

// The header's keys ("section.key" as `# section: key = value` lines give them), named once
// for the writer, the reader and the messages.
namespace header_key {
inline constexpr const char* scene = "scene";  // the scene file as named when the run was made
inline constexpr const char* seed = "seed";
inline constexpr const char* amplitude = "shaking.amplitude_m";
inline constexpr const char* frequency = "shaking.frequency_Hz";
inline constexpr const char* duration = "shaking.duration_s";
inline constexpr const char* gamma = "shaking.gamma";
inline constexpr const char* pgv = "shaking.pgv_m_s";
inline constexpr const char* count = "bed.count";
inline constexpr const char* porosity = "bed.porosity";
inline constexpr const char* water_level = "bed.water_level_m";
inline constexpr const char* saturated = "bed.saturated";
inline constexpr const char* radius = "intruder.radius_m";
inline constexpr const char* density = "intruder.density_kg_m3";
inline constexpr const char* h0 = "intruder.h0_m";
inline constexpr const char* h0_level = "intruder.h0_level_m";
inline constexpr const char* h_iso = "intruder.h_iso_m";
inline constexpr const char* rested = "rest.rested";
inline constexpr const char* floor_moves = "floor_moves";
inline constexpr const char* dt = "dt_s";
inline constexpr const char* output_interval = "output_interval_s";
inline constexpr const char* accel_window = "accel_window_s";
inline constexpr const char* accel_sd = "accel.sd_m_s2";
inline constexpr const char* stopped_early = "stopped early";
inline constexpr const char* run_key = "sweep.key";
inline constexpr const char* motion_file = "motion_file";
inline constexpr const char* motion_hash = "motion.fnv1a64";
inline constexpr const char* scene_hash = "effective_scene.fnv1a64";
inline constexpr const char* scene_lines = "effective_scene.lines";
}  // namespace header_key

// How settling the intruder ended (`# rest:`), as dem::RestState has it.
struct RunRest {
  bool rested = true;
  std::optional<double> intruder_ke, intruder_threshold;  // J
  std::optional<double> grains_ke, grains_threshold;      // J
  std::optional<double> settle_time;                      // s
  std::optional<long> packing_rows_unrested;              // none: "unknown"
};

// The run's own G.E.L. statistic (`# accel:`), as dem::AccelSummary has it.
struct RunAccel {
  double sd = 0.0;                        // m/s^2, over `window`
  std::optional<double> sample_interval;  // s
  std::optional<double> window;           // s
  std::optional<long> accelerations;
  std::vector<double> windows, sds;  // s and m/s^2: sd_<W>ms_m_s2, W = 1000 x window
};

// The record that drove the walls (`# motion_file:` and `# motion:`), for a run under a
// record: which file, which samples (their hash), how it was cut and scaled, and its
// intensity measures as driven (motion/intensity.hpp, after the window and the scale).
struct RunMotion {
  std::string file;             // as opened when the run was made
  std::uint64_t fnv1a64 = 0;    // of the prepared samples (io/dem_shaking.hpp wall_record)
  double factor = 1.0;          // 1, the scale applied
  std::string window = "none";  // none | start-end | d5-95
  long samples = 0;
  double dt = 0.0;              // s
  double pga = 0.0, pgv = 0.0;  // m/s^2, m/s (baseline-corrected v)
  double arias = 0.0;           // m/s
  double d5_95 = 0.0;           // s
};

// The scene the run was made with, every table after --set overrides, as TOML (the header's
// `# | ` lines), and its FNV-1a 64-bit hash, checked when read.
struct EffectiveScene {
  std::string toml;
  std::uint64_t fnv1a64 = 0;
  int first_line = 0, last_line = 0;  // header lines of the block (messages); 0: not from a file
};

struct RunHeader {
  std::string source;                // the file, for messages
  std::map<std::string, int> lines;  // header_key -> line in `source` (messages)

  std::optional<std::string> scene;   // the scene file as named, relative to where the run was made
  std::optional<std::uint64_t> seed;  // the packing seed
  // shaking
  std::optional<double> amplitude;  // m
  std::optional<double> frequency;  // Hz
  std::optional<double> duration;   // s, asked for (a run that stopped early recorded less)
  std::optional<double> gamma;      // 1, PGA / g
  std::optional<double> pgv;        // m/s
  // bed
  std::optional<long> count;          // grains
  std::optional<double> porosity;     // 1, measured after packing
  std::optional<double> water_level;  // m
  std::optional<bool> saturated;
  // intruder
  std::optional<double> radius;    // m
  std::optional<double> density;   // kg/m^3
  std::optional<double> h0;        // m, below the bed surface beside it, at rest
  std::optional<double> h0_level;  // m, the same below the fixed water level
  std::optional<double> h_iso;     // m; none with h_iso_given: no isostatic depth
  bool h_iso_given = false;        // the key was present (possibly "none")
  // how it was made
  std::optional<RunRest> rest;
  std::optional<bool> floor_moves;
  std::optional<double> dt;               // s
  std::optional<double> output_interval;  // s
  std::optional<double> accel_window;     // s, ay before it is start-up noise
  std::optional<RunAccel> accel;
  std::optional<std::string> stopped_early;  // why the run stopped before its duration
  std::optional<std::uint64_t> run_key;      // `# sweep: key`, the sweep's comparability key
  std::optional<RunMotion> motion;           // a run under a record; none: the sine of `shaking:`
  std::optional<EffectiveScene> effective_scene;

  // "file:line" of a key's header line, or the file when it has none.
  [[nodiscard]] std::string where(const std::string& key) const;
  // The one message for a key a consumer needs and the header lacks: `need` says what it is.
  [[nodiscard]] ConfigProblem missing(const std::string& key, const std::string& need) const;
};

// Issue 13 item 8: a run that shook for less than one period has no regime to tell (its
// chi cannot have dropped, its acceleration s.d. has no cycle to average over). `shaken_s`
// is the shaking the run recorded, `frequency_hz` its frequency; a relative 1e-9 slack keeps
// a run of exactly one period (a rounded duration) a run.
bool shorter_than_a_period(double shaken_s, double frequency_hz);

}  // namespace liquefy::analysis
