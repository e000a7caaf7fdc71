// Regime of a measured trajectory (DEM run or experiment) by the paper's criteria (section
// "Thresholds delimiting flow types"): rigid if the normalized emerged volume chi dropped by
// less than chi_drop; otherwise G.E.L. if the s.d. of the intruder's vertical acceleration
// exceeds accel_sd, else H.L.
#pragma once

#include <span>
#include <string>

#include "liquefy/physics/thresholds.hpp"

namespace liquefy::analysis {

struct RegimeCriteria {
  double chi_drop = 0.05;  // 1: 5 % for simulations, 10 % for experiments
  double accel_sd = 0.6;   // m/s^2
};

// The paper's two rigid thresholds: a simulation is rigid below a 5 % drop of chi, an
// experiment (noisier: the sphere's position is read from images) below 10 %.
enum class DataKind { simulation, experiment };
inline RegimeCriteria regime_criteria(DataKind kind) {
  RegimeCriteria c;
  c.chi_drop = kind == DataKind::experiment ? 0.10 : 0.05;
  return c;
}

struct RunClass {
  physics::Regime regime = physics::Regime::rigid;
  double chi_drop = 0.0;  // 1, 1 - chi at the end
  double accel_sd = 0.0;  // m/s^2, s.d. of the vertical acceleration samples
  // Where accel_sd came from: the run's own statistic (sampled every 1e-4 s inside the run,
  // the CSV's `# accel: sd_m_s2` line), or, for runs written before it, the estimate from
  // the CSV rows' ay (which depends on the output interval).
  bool accel_from_run = false;
  // The run shook for less than one period (shorter_than_a_period, run_header.hpp): no
  // regime can be told, whatever chi_drop and accel_sd say (issue 13 item 8).
  bool too_short = false;
  // "rigid" | "hl" | "gel", or "too_short": what tables and reports print for the run.
  [[nodiscard]] std::string label() const {
    return too_short ? "too_short" : std::string(physics::regime_names.name(regime));
  }
  // Whether the run is of regime r (never, when too short).
  [[nodiscard]] bool is(physics::Regime r) const { return !too_short && regime == r; }
};

// chi and the vertical acceleration ay, sampled over the shaking (same length or not).
RunClass classify_run(std::span<const double> chi, std::span<const double> ay, const RegimeCriteria& c = {});
// The same with the acceleration s.d. already known (the run's own, DemSummary::accel).
RunClass classify_run_sd(std::span<const double> chi, double accel_sd, const RegimeCriteria& c = {});

}  // namespace liquefy::analysis
