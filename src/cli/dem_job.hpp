// One DEM run with its files, shared by `liquefy dem` and `liquefy sweep`: resume from the
// checkpoint or start from a packed bed, shake in chunks (VTK frames and checkpoints between
// them), classify by the paper's criteria, write the trajectory CSV and chart.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/regime.hpp"
#include "liquefy/analysis/run_header.hpp"
#include "liquefy/dem/run.hpp"

namespace liquefy::cli {

struct DemJob {
  std::string scene_source;  // the scene file, for headers
  const dem::DemScene* scene = nullptr;
  dem::ShakeSpec shake;
  int threads = 1;
  std::string out_csv, plot_png, vtk_dir, checkpoint;  // empty: not written
  double vtk_every = 0.05;                             // s of simulated time
  double checkpoint_every = 60.0;                      // s of wall time
  // More '# ' lines for the CSV, from the run's result (the sweep's index row).
  std::function<std::vector<std::string>(const struct DemJobResult&)> extra_header;
  // Shake even when the intruder did not come to rest within dem.settle_time (the CSV then
  // says rest: rested = false); otherwise that is a NumericalError before shaking.
  bool allow_unrested = false;
  // On SIGINT/SIGTERM (cli/interrupt.hpp): write the trajectory so far, marked "stopped
  // early: interrupted" (dem), or only the checkpoint (sweep, where a CSV means finished).
  bool partial_on_interrupt = true;
  // The record that drives the walls (shake.record), for the CSV's header; none: a sine.
  std::optional<analysis::RunMotion> motion{};
};

struct DemJobResult {
  dem::DemSummary summary;
  analysis::RunClass cls;
  std::optional<dem::Instability> failure;  // the run stopped early; the CSV has what came before
  double wall_s = 0, shake_wall_s = 0;      // s
  double shake_rate = 0;                    // particle-steps per wall second, shaking stage only
  bool resumed = false;
  std::vector<std::string> header;  // the CSV's metadata lines
};

// Stage name, simulated time, total (<= 0 unknown), fraction done.
using JobProgress = std::function<void(const std::string&, double, double, double)>;

// `bed` is called only when the run does not resume from its checkpoint. The checkpoint is
// removed when the run completes; an unstable run keeps it (the state just before). A run
// whose intruder did not come to rest throws NumericalError (exit 3) with the energies
// reached, unless job.allow_unrested.
DemJobResult run_dem_job(const DemJob& job, const std::function<dem::Bed()>& bed, const JobProgress& progress);

// The bed for a scene from the cache directory (empty: the default), packed and cached if absent.
dem::Bed cached_or_packed_bed(const dem::DemScene& scene, const std::string& cache_dir, int threads,
                              const JobProgress& progress);

}  // namespace liquefy::cli
