// `liquefy sweep ... --sbatch N`: the Slurm job-array script of the same sweep, so that users
// do not hand-write it. A checked template, not a scheduler of our own.
#pragma once

#include <cstddef>
#include <string>

#include "commands.hpp"

namespace liquefy::cli {

// A bash script for `sbatch`: N array tasks, task I running this sweep (the same scene,
// overrides, grid and settings, paths made absolute) with --shard I/N into one shared --out
// directory, --jobs from the task's CPUs. Extra arguments to the script go to liquefy (e.g.
// `SLURM_ARRAY_TASK_ID=1 bash job.sh --list` lists task 1's runs). `binary` is the liquefy to
// run, `total` the sweep's run count (N <= total is checked by the caller).
std::string sbatch_script(const SweepCommandOptions& o, int tasks, std::size_t total, const std::string& binary);

}  // namespace liquefy::cli
