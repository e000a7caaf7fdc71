// One measured run analysed as the paper does: its conditions from the header metadata, its
// regime (classify_run), its half-life and sinking law (half_life.hpp), and t_half * PGV, the
// quantity that collapses all H.L. runs. Pure: the Trajectory comes from io's reader.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/ensemble.hpp"
#include "liquefy/analysis/half_life.hpp"
#include "liquefy/analysis/regime.hpp"
#include "liquefy/analysis/run_header.hpp"
#include "liquefy/analysis/trajectory.hpp"
#include "liquefy/core/error.hpp"

namespace liquefy::analysis {

// What the analysis needs of a run's header (run_header.hpp, read and range-checked by io):
// the shaking and the bed it was made with. run_conditions throws one ConfigError naming the
// file and every required key that is missing.
struct RunConditions {
  double gamma = 0.0;              // 1, "shaking.gamma", PGA / g
  double frequency = 0.0;          // Hz, "shaking.frequency_Hz"
  double pgv = 0.0;                // m/s, "shaking.pgv_m_s"
  bool saturated = true;           // "bed.saturated" (true | false)
  double h0 = 0.0;                 // m, "intruder.h0_m"; absent: the first sample's h, by definition h0
  std::optional<double> h_iso;     // m, "intruder.h_iso_m"; "none": no isostatic depth
  bool h_iso_given = false;        // the key was present (possibly "none")
  std::optional<double> porosity;  // 1, "bed.porosity" when present
  double accel_window = 0.0;       // s, "accel_window_s": ay before it is start-up noise (0: none)
};
RunConditions run_conditions(const Trajectory& t);

// A run whose header says `rest: rested = false` (`liquefy dem --allow-unrested`): the
// intruder was still moving when shaking began, so its h0 and sinking are not a rested run's.
// Returns the problem naming the file, its header line and the energies, for analyze, phase
// and fit to refuse it unless told `allow_flag`; nothing for a rested run, or for one written
// before the key existed (those ran under the same 5 s cap, but did not record its outcome).
// (A value other than true | false is the reader's problem: the file does not read.)
std::optional<ConfigProblem> unrested_problem(const Trajectory& t, const std::string& allow_flag = "--allow-unrested");

// The one classification of a run, for `liquefy dem` (on its own rows and header) as for
// analyze, phase and fit: the paper's criteria on chi and on the run's own acceleration s.d.
// (the header's `accel.sd_m_s2`; for runs written before it, the rows' ay from the header's
// accel_window_s on), and too_short when it shook for less than one period.
RunClass classify_trajectory(const Trajectory& t, const RegimeCriteria& c = {});

struct AnalysisOptions {
  RegimeCriteria criteria;  // default: simulations (5 %); regime_criteria(DataKind::experiment) for 10 %
  HalfLifeOptions half_life;
  // The h_inf grid's centre: the isostatic depth (the paper's procedure), or the run's final
  // depth, for runs that level off short of isostasy (the bundled DEM's stop near 0.7 h_iso,
  // outside the paper's +-15 % grid).
  bool h_inf_from_final = false;
  // Compare the exponential and logarithmic laws (RunAnalysis::laws, law); false: leave them
  // unfitted (law none), for a caller that needs only the half-life: the comparison is a grid
  // of regressions over the whole run, most of the analysis' cost on a 10 s run.
  bool laws = true;
};

// The sinking law of a run: exp, log, or slow (log fits better and the run is not rigid:
// the paper's *slow liquefaction*); none when it could not be fitted.
enum class SinkingLaw { none, exp, log, slow };
inline constexpr auto sinking_law_names =
    make_names(std::pair{SinkingLaw::none, "none"}, std::pair{SinkingLaw::exp, "exp"},
               std::pair{SinkingLaw::log, "log"}, std::pair{SinkingLaw::slow, "slow"});

struct RunAnalysis {
  std::string source;
  RunConditions conditions;
  RunClass cls;              // regime, chi_drop, accel_sd (m/s^2)
  double chi_final = 0.0;    // 1
  HalfLifeResult half_life;  // attempted for H.L. and G.E.L. runs; rigid: not_sinking
  LawComparison laws;
  SinkingLaw law = SinkingLaw::none;
  std::optional<double> t_half_pgv;           // m, t_half * PGV when the half-life is ok
  [[nodiscard]] std::string summary() const;  // a few lines for a report
};

// Throws ConfigError (file, key) when a key the analysis needs is missing: the shaking keys
// always, intruder.h_iso_m when the run is not rigid.
RunAnalysis analyze_trajectory(const Trajectory& t, const AnalysisOptions& options = {});

// Whether a run is one of the H.L. runs a summary's t_half * PGV is over: H.L. on a saturated
// bed (a dry bed has no isostasy to sink towards).
bool counts_as_hl(const RunAnalysis& a);

// What `liquefy analyze` (and the Python module's analyze) reports over a set of runs: the
// count per regime (runs too short for one are counted apart), the dry runs, and the spread
// of t_half * PGV over the runs that count as H.L. and have a half-life.
// With the trajectories too: how t_50 scales with PGV over the H.L. sine runs (t_50 ~ PGV^b,
// power_law_exponent over the runs grouped by ensemble_key, a seed counted once per point;
// the drag law's time scale C / PGV says b = -1).
struct RunsSummary {
  long rigid = 0, hl = 0, gel = 0, dry = 0, too_short = 0;
  Spread t_half_pgv;  // m
  PowerLaw t_50_pgv;  // 1; NaN without trajectories or with fewer than two PGVs
  // Whether t_50_pgv is worth saying: an exponent over three PGVs or more (two give a line,
  // not a test). Its interval may still be NaN (no seeds to resample).
  [[nodiscard]] bool has_t_50_pgv() const { return std::isfinite(t_50_pgv.exponent) && t_50_pgv.distinct_x >= 3; }
};
RunsSummary summarize_runs(const std::vector<RunAnalysis>& runs);
// `trajectories[i]` is the run `runs[i]` was analysed from.
RunsSummary summarize_runs(const std::vector<RunAnalysis>& runs, const std::vector<Trajectory>& trajectories);

}  // namespace liquefy::analysis
