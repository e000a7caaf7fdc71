// Reading and analysing measured runs (analyze, and the Python module's analyze): one owner for
// the rules, so both refuse the same runs with the same messages.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/analysis/trajectory.hpp"

namespace liquefy::io {

struct AnalyzedRuns {
  std::vector<analysis::RunAnalysis> runs;         // in the order of the files
  std::vector<analysis::Trajectory> trajectories;  // the same runs' trajectories
};

// Reads and analyses each of `paths` (expand_run_paths' output). Every file's problems are
// collected and thrown at once (a sweep with several bad runs is fixed in one pass); a run
// whose intruder was not at rest when shaking began is one of them unless `allow_unrested`.
// `before_each(i)` is called before file i is read (a progress report; it may throw to stop).
AnalyzedRuns analyze_run_files(const std::vector<std::string>& paths, const analysis::AnalysisOptions& options,
                               bool allow_unrested, const std::function<void(std::size_t)>& before_each = {},
                               const std::string& allow_flag = "--allow-unrested");

}  // namespace liquefy::io
