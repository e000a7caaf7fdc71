#include "liquefy/analysis/regime.hpp"

#include <gsl/gsl_statistics_double.h>

namespace liquefy::analysis {

RunClass classify_run(std::span<const double> chi, std::span<const double> ay, const RegimeCriteria& c) {
  return classify_run_sd(chi, ay.size() > 1 ? gsl_stats_sd(ay.data(), 1, ay.size()) : 0.0, c);
}

RunClass classify_run_sd(std::span<const double> chi, double accel_sd, const RegimeCriteria& c) {
  RunClass r;
  r.chi_drop = chi.empty() ? 0.0 : 1.0 - chi.back();
  r.accel_sd = accel_sd;
  if (r.chi_drop < c.chi_drop)
    r.regime = physics::Regime::rigid;
  else
    r.regime = r.accel_sd > c.accel_sd ? physics::Regime::gel : physics::Regime::hl;
  return r;
}

}  // namespace liquefy::analysis
