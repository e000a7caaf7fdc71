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
#include "liquefy/io/run_paths.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/motion/record_law.hpp"

namespace liquefy::cli {

// Flags every scene-reading command shares.
struct SceneArgs {
  std::string scene;                   // path of the TOML scene
  std::vector<std::string> overrides;  // --set table.key=value
  bool json = false;                   // one JSON object on stdout instead of the report
};
void add_scene_args(CLI::App& cmd, SceneArgs& args);
// --motion FILE on a scene command (thresholds, sink): the record replaces the scene's [shaking].
void add_motion_arg(CLI::App& cmd, std::string& motion);
// Loads the scene (with --motion's record when `motion` is not empty) and prints its warnings to stderr.
io::LoadedScene load(const SceneArgs& args, const std::string& motion = "");
// The same, throwing `problems` (found in the flags already) together with the scene's own,
// the scene's first, so one run reports everything wrong at once.
io::LoadedScene load_reporting(const SceneArgs& args, std::vector<ConfigProblem> problems,
                               const std::string& motion = "");
// --tolerance over [solver] tolerance, checked where every option is (SinkOptions::problems())
// and reported against the flag.
void apply_tolerance_flag(sinking::SinkOptions& solver, const std::optional<double>& tolerance);
// Problems with output paths (flag, path): one that is the scene file, or two that are one file.
std::vector<ConfigProblem> output_clashes(const std::string& scene,
                                          const std::vector<std::pair<std::string, std::string>>& outputs);

// What a command line that CLI11 refused got wrong, in the user's terms: a command, flag or
// `--set` spelled nearly right gets the nearest name; else CLI11's own message. `args` are
// argv[1..].
std::string explain_parse_error(CLI::App& app, const CLI::ParseError& e, const std::vector<std::string>& args);

// A warning on stderr when `flag` asks for more threads or runs side by side than the machine
// has cores: they then share cores, which for the DEM's barriers is much slower, not faster.
void warn_if_oversubscribed(const std::string& flag, int asked);

// The report's drag source and origin from where the scene (or a calibration) set C.
void set_drag_provenance(sinking::SinkReport& report, const io::LoadedScene& loaded);

struct ThresholdsOptions {
  SceneArgs scene;
  std::string plot_png;     // --plot: the regime map (needs gnuplot)
  std::string calibration;  // --calibration: a drag.toml whose runs' PGV range the map shades
  bool map = false;         // --map: the map's curves in --json (also with --plot), without drawing
  std::string motion;       // --motion FILE: a record replacing [shaking]
};
void setup_thresholds(CLI::App& app, ThresholdsOptions& opts);
int run_thresholds(const ThresholdsOptions& opts, std::ostream& out);

struct SinkCommandOptions {
  SceneArgs scene;
  std::string out_csv;     // --out: trajectory CSV
  std::string plot_png;    // --plot: chi(t), h(t) chart
  std::string model;       // --model: overrides [solver] model
  std::string integrator;  // --integrator: overrides [solver] integrator
  bool list_integrators = false;
  std::string calibration;  // --calibration: a drag.toml whose [drag] replaces the scene's
  std::string batch;        // --batch: a CSV of sites, one scene per row (sink_batch_command.cpp)
  int threads = 0;          // --threads for --batch; 0: all cores
  std::string id_column;    // --id-column for --batch: a column copied to each result row
  bool no_progress = false;
  std::optional<double> tolerance;  // --tolerance: overrides [solver] tolerance (auto's accuracy)
  bool explain = false;             // --explain: print every rung auto weighed
  std::string motion;               // --motion FILE: a record replacing [shaking]
  std::string record_law;  // --record-law: how a record drives the drag (motion/record_law.hpp); empty: the default
};
void setup_sink(CLI::App& app, SinkCommandOptions& opts);
int run_sink_command(const SinkCommandOptions& opts, std::ostream& out);
int run_sink_batch(const SinkCommandOptions& opts, std::ostream& out);

struct FitCommandOptions {
  std::vector<std::string> paths;  // CSV files, or directories: every *.csv but index.csv
  std::string scene;               // --scene: intruder and grains; default: the runs' "# scene:"
  std::string out_toml;            // --out: the calibration file
  std::string plot_png;            // --plot: each run's chi(t) over the model's
  std::string model = "inertial";  // --model
  std::string algorithm = "LN_BOBYQA";
  std::string optimizer = "lm";  // --optimizer: lm | nlopt (the --algorithm)
  std::string initial;           // --initial: a calibration file giving the start values
  bool fit_exponent = false, fit_depth_factor = false, depth_factor_per_run = false;
  std::optional<double> constant, exponent, factor;                  // start values (m, 1, 1)
  std::vector<double> constant_range, exponent_range, factor_range;  // LO HI each
  int max_evaluations = 5000;  // fit::default_fit_optimizer()'s: enough for a factor per run of ~15 runs
  double x_rel_tol = 1e-8, f_rel_tol = 1e-12;
  std::vector<std::string> half_lives;  // FILE=SECONDS: measured half-lives (override the analysis)
  bool no_leave_one_out = false, no_compare = false;
  bool compare_from_start = false;  // the comparison's NLopt fits from the start values too
  std::string record_law = std::string(motion::default_record_law);  // --record-law: record-driven runs' law
  int threads = 0;                                                   // --threads: 0 = all cores
  bool json = false;
  bool no_progress = false;     // no progress line on a terminal
  bool allow_unrested = false;  // fit runs whose header says rest: rested = false
  int bootstrap = 0;            // --bootstrap N: refits over resampled seeds (0: none)
};
void setup_fit(CLI::App& app, FitCommandOptions& opts);
int run_fit(const FitCommandOptions& opts, std::ostream& out);

struct DemCommandOptions {
  SceneArgs scene;
  std::optional<double> amplitude, gamma, frequency, duration;  // override [shaking]
  std::string out_csv, plot_png, vtk_dir, checkpoint, bed_cache;
  double vtk_every = 0.05;         // s
  double checkpoint_every = 60.0;  // s of wall time
  int threads = 0;                 // 0: automatic
  bool no_progress = false;
  bool allow_unrested = false;  // shake an intruder that did not come to rest (marked in the CSV)
  std::string motion;           // --motion FILE: a record drives the walls instead of [shaking]
};
void setup_dem(CLI::App& app, DemCommandOptions& opts);
int run_dem(const DemCommandOptions& opts, std::ostream& out);

struct SweepCommandOptions {
  SceneArgs scene;
  std::string gamma, amplitude, frequency;  // grid specs (io::parse_grid)
  std::optional<double> duration;           // s; default [shaking] duration
  std::string medium = "saturated";         // saturated | dry | both
  std::string out_dir, bed_cache, shard;
  std::optional<std::string>
      seeds;                       // --seeds N: realizations per point (io::parse_seeds); empty: one, the scene's seed
  double checkpoint_every = 60.0;  // s of wall time
  int jobs = 0;                    // runs side by side; 0: the machine's cores
  bool list = false, no_progress = false;
  bool allow_unrested = false;       // as dem's: shake runs that did not come to rest
  std::optional<int> sbatch;         // --sbatch N: print the Slurm job-array script, run nothing
  std::vector<std::string> motions;  // --motion FILE (repeatable): records instead of a sine grid
  std::string target_pga, scale;     // grids over each record's scaling (g | factor), io::parse_grid
};
void setup_sweep(CLI::App& app, SweepCommandOptions& opts);
int run_sweep(const SweepCommandOptions& opts, std::ostream& out);

// Trajectory CSVs named by PATH arguments (io/run_paths.hpp: the Python module's rule too).
using io::expand_run_paths;
// Problems with outputs that are also inputs (flag, path).
std::vector<ConfigProblem> outputs_among_inputs(const std::vector<std::string>& inputs,
                                                const std::vector<std::pair<std::string, std::string>>& outputs);

struct AnalyzeOptions {
  std::vector<std::string> paths;  // trajectory CSVs or directories of them
  bool json = false;               // one JSON object {runs, summary} instead of the table
  bool experiment = false;         // rigid below a 10 % drop of chi (experiments), not 5 %
  bool h_inf_from_final = false;   // the half-life's h_inf grid around the final depth, not h_iso
  bool allow_unrested = false;     // analyse runs whose header says rest: rested = false
  std::string out_csv;             // --out: the table as CSV
  std::string master_png;          // --master-curve: chi against t * PGV for the H.L. runs
  std::string half_life_png;       // --half-life-chart: t_half against PGV
  std::string calibration;         // --calibration: the fitted law drawn on that chart
};
void setup_analyze(CLI::App& app, AnalyzeOptions& opts);
int run_analyze(const AnalyzeOptions& opts, std::ostream& out);

struct PhaseOptions {
  std::vector<std::string> paths;  // trajectory CSVs or directories of them
  std::string plot_png;            // --plot: the (f, Gamma) phase diagram
  std::string scene;               // --scene: the scene for the analytic boundaries (default: the runs' "scene")
  std::string out_csv;             // --out: the points with measured and predicted regime
  bool json = false;
  bool experiment = false;
  bool allow_unrested = false;  // place runs whose header says rest: rested = false
};
void setup_phase(CLI::App& app, PhaseOptions& opts);
int run_phase(const PhaseOptions& opts, std::ostream& out);
// `chart dem-cost`'s own options: the axes (io::parse_grid specs; empty: around the scene's own
// values), the shaking, the realizations per point, where the runs are kept, and how many run
// side by side. problems() checks what needs no scene; the grids are checked against it.
struct DemCostOptions {
  std::string dt, grains, width, runs_dir, bed_cache;
  double gamma = 0.15;                        // 1, in the H.L. band of the bundled scenes
  std::optional<double> frequency, duration;  // Hz, s; default [shaking]
  int seeds = 1;                              // packed beds per point: seeds s, s+1, ... of [dem] seed
  int jobs = 0;                               // 0: the machine's cores
  bool no_progress = false;
  // Keys are the flags ("--gamma").
  std::vector<ConfigProblem> problems() const;
  // The dem-cost flags that were given (those with no default to compare against, and
  // --seeds other than 1): the other charts refuse them.
  std::vector<std::string> given_flags() const;
};

struct ChartCommandOptions {
  std::string kind;  // work-precision | stiffness | dem-cost
  SceneArgs scene;
  std::string out_csv, plot_png;
  int repeats = 3;  // timed solves per point (median); not dem-cost's
  DemCostOptions dem_cost;
};
void setup_chart(CLI::App& app, ChartCommandOptions& opts);
int run_chart(const ChartCommandOptions& opts, std::ostream& out);
// The dem-cost chart: `opts.dem_cost` with the chart's scene and outputs.
int run_dem_cost(const ChartCommandOptions& opts, std::ostream& out);

struct MotionCommandOptions {
  std::string file;                  // the record (io/motion_reader.hpp's formats)
  std::string format;                // --format: at2 | csv | two-column; empty: detected
  std::optional<double> dt;          // --dt: s, a two-column file's sample interval
  std::string units;                 // --units: a two-column file's units; empty: its comment, else m/s^2
  bool no_resample = false;          // --no-resample: an uneven CSV is an error
  std::optional<double> start, end;  // --start, --end: s, the window in the record's times
  std::string window;                // --window: d5-95
  std::optional<double> scale;       // --scale: factor (after the window)
  std::optional<double> target_pga;  // --target-pga: g (after the window)
  std::string scene;                 // --scene: thresholds to measure the record against
  std::string out_csv, plot_png;     // --out: t_s,a_m_s2,v_m_s,d_m; --plot: a, v, d against t
  bool json = false;
  // `motion synth`: a synthetic record (motion/synthetic.hpp) written to synth_out (AT2).
  bool synth = false;
  std::optional<double> synth_pga, synth_duration, synth_f0, synth_zeta, synth_dt;
  std::optional<long> synth_seed;
  std::string synth_out;
};
void setup_motion(CLI::App& app, MotionCommandOptions& opts);
int run_motion(const MotionCommandOptions& opts, std::ostream& out);

struct LessonOptions {
  SceneArgs scene;
  std::string out_html;  // --out: the self-contained lesson page
  std::string dem_csv;   // --dem: a DEM run whose chi(t) the page draws beside the model's
};
void setup_lesson(CLI::App& app, LessonOptions& opts);
int run_lesson(const LessonOptions& opts, std::ostream& out);

}  // namespace liquefy::cli
