// The liquefy subcommands. Each has an options struct, a setup_<cmd>(CLI::App&) that binds
// its flags, and a run_<cmd>(const Options&, std::ostream&) that does the work with no CLI
// types, so every subcommand can be driven without argv. main.cpp only wires them.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_reader.hpp"

namespace liquefy::cli {

// Flags every scene-reading command shares.
struct SceneArgs {
  std::string scene;                   // path of the TOML scene
  std::vector<std::string> overrides;  // --set table.key=value
  bool json = false;                   // one JSON object on stdout instead of the report
};
void add_scene_args(CLI::App& cmd, SceneArgs& args);
// Loads the scene and prints its warnings to stderr.
io::LoadedScene load(const SceneArgs& args);
// Problems with output paths (flag, path): one that is the scene file, or two that are one file.
std::vector<ConfigProblem> output_clashes(const std::string& scene,
                                          const std::vector<std::pair<std::string, std::string>>& outputs);

struct ThresholdsOptions {
  SceneArgs scene;
};
void setup_thresholds(CLI::App& app, ThresholdsOptions& opts);
int run_thresholds(const ThresholdsOptions& opts, std::ostream& out);

struct SinkCommandOptions {
  SceneArgs scene;
  std::string out_csv;   // --out: trajectory CSV
  std::string plot_png;  // --plot: chi(t), h(t) chart
  std::string model;     // --model: overrides [solver] model
  std::string integrator;  // --integrator: overrides [solver] integrator
  bool list_integrators = false;
};
void setup_sink(CLI::App& app, SinkCommandOptions& opts);
int run_sink_command(const SinkCommandOptions& opts, std::ostream& out);

struct DemCommandOptions {
  SceneArgs scene;
  std::optional<double> amplitude, gamma, frequency, duration;  // override [shaking]
  std::string out_csv, plot_png, vtk_dir, checkpoint, bed_cache;
  double vtk_every = 0.05;         // s
  double checkpoint_every = 60.0;  // s of wall time
  int threads = 0;                 // 0: automatic
  bool no_progress = false;
};
void setup_dem(CLI::App& app, DemCommandOptions& opts);
int run_dem(const DemCommandOptions& opts, std::ostream& out);

struct SweepCommandOptions {
  SceneArgs scene;
  std::string gamma, amplitude, frequency;  // grid specs (io::parse_grid)
  std::optional<double> duration;           // s; default [shaking] duration
  std::string medium = "saturated";         // saturated | dry | both
  std::string out_dir, bed_cache, shard;
  double checkpoint_every = 60.0;           // s of wall time
  int jobs = 0;                             // runs side by side; 0: the machine's cores
  bool list = false, no_progress = false;
};
void setup_sweep(CLI::App& app, SweepCommandOptions& opts);
int run_sweep(const SweepCommandOptions& opts, std::ostream& out);

struct ChartCommandOptions {
  std::string kind;  // work-precision | stiffness
  SceneArgs scene;
  std::string out_csv, plot_png;
  int repeats = 3;  // timed solves per point (median)
};
void setup_chart(CLI::App& app, ChartCommandOptions& opts);
int run_chart(const ChartCommandOptions& opts, std::ostream& out);

}  // namespace liquefy::cli
