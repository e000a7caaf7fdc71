// The parts of the integrator interface every integrator shares: option and schedule checks,
// the default absolute tolerance, and resetting a result for reuse.
#include "liquefy/sinking/integrator.hpp"

#include <cmath>

#include "liquefy/core/error.hpp"

namespace liquefy::sinking {

void IntegrationResult::clear() {
  t.clear();
  h.clear();
  v.clear();
  status = IntegrationStatus::failed;
  t_reached = 0.0;
  t_settled.reset();
  t_full_immersion.reset();
  t_bottom.reset();
  stats = {};
  message.clear();
}

Problems IntegratorOptions::problems() const {
  Problems out;
  if (!(rtol > 0.0 && rtol < 1.0)) out.push_back({"", "rtol", "= " + fmt(rtol) + " violates 0 < rtol < 1"});
  if (!(atol >= 0.0 && std::isfinite(atol)))
    out.push_back({"", "atol", "= " + fmt(atol) + " violates 0 <= atol < inf"});
  if (!(fixed_step >= 0.0 && std::isfinite(fixed_step)))
    out.push_back({"", "fixed_step",
                   "= " + fmt(fixed_step) + " violates 0 <= fixed_step < inf (0: a tenth of the output interval)"});
  if (max_steps < 1) out.push_back({"", "max_steps", "= " + std::to_string(max_steps) + " violates max_steps >= 1"});
  return out;
}

void check_schedule(const Schedule& s) {
  std::vector<ConfigProblem> ps;
  const bool t_ok = s.t_end >= 0.0 && std::isfinite(s.t_end);
  const bool dt_ok = s.output_interval > 0.0 && std::isfinite(s.output_interval);
  if (!t_ok) ps.push_back({"", "schedule.t_end", "= " + fmt(s.t_end) + " violates 0 <= t_end < inf"});
  if (!dt_ok)
    ps.push_back(
        {"", "schedule.output_interval", "= " + fmt(s.output_interval) + " violates 0 < output_interval < inf"});
  // Compared as doubles, before any integrator casts the count to an integer.
  if (t_ok && dt_ok && !(s.t_end / s.output_interval <= max_schedule_points))
    ps.push_back({"", "schedule.output_interval",
                  "= " + fmt(s.output_interval) + " gives t_end / output_interval = " +
                      fmt(s.t_end / s.output_interval) + " output points, violates <= " + fmt(max_schedule_points)});
  if (!std::isfinite(s.h0)) ps.push_back({"", "schedule.h0", "is not finite"});
  if (!ps.empty()) throw ConfigError(std::move(ps));
}

bool Integrator::supports(const SinkingProblem& problem, const Schedule&, std::string* why) const {
  if (problem.model == Model::linear && !problem.p.h_eq) {
    if (why) *why = "the linear model needs an isostatic equilibrium (rho_B < rho_eff)";
    return false;
  }
  return true;
}

void Integrator::begin(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) const {
  out.clear();
  check_schedule(schedule);
  std::string why;
  if (!supports(problem, schedule, &why)) throw ConfigError("", "--integrator " + std::string(name()), why);
}

double absolute_tolerance(const IntegratorOptions& opts, const SinkingProblem& problem) {
  return opts.atol > 0.0 ? opts.atol : opts.rtol * physics::shape_height(problem.p.shape);
}

}  // namespace liquefy::sinking
