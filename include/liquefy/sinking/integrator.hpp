// Integrators of the sinking models behind one interface, and their registry by name.
// What to solve is a SinkingProblem, how far and what to watch for is a Schedule, what
// happened is an IntegrationResult (a status, never an exception, for "did not get there").
// Adding an integrator is one entry in integrator_registry() (src/sinking/registry.cpp); the
// shared pieces of the interface (options, schedule checks, results) are in integrator.cpp.
#pragma once

#include "liquefy/core/error.hpp"

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/names.hpp"
#include "liquefy/sinking/model.hpp"

namespace liquefy::sinking {

struct IntegratorOptions {
  double rtol = 1e-8;       // 1, relative tolerance: tighter costs more steps
  double atol = 0.0;        // m, absolute tolerance on h; 0: rtol x intruder height
  long max_steps = 100000;  // internal steps per trajectory before giving up (a status)
  // s, the step of the fixed-step methods (euler, rk4); 0: a tenth of the output interval.
  // Smaller is more accurate and costs proportionally more; adaptive methods ignore it.
  double fixed_step = 0.0;

  // Problems with the options, one string each ("rtol = 0 violates 0 < rtol < 1").
  [[nodiscard]] Problems problems() const;
};

// The span to integrate and the events that end or mark it.
struct Schedule {
  double h0 = 0.0;     // m, initial immersed depth
  double v0 = 0.0;     // m/s, initial velocity (inertial model; the paper starts at rest)
  double t_end = 0.0;  // s, hard end: the shaking duration or a safety cap
  // t_end is a safety cap, not the end of shaking: reaching it is status time_cap (the
  // intruder had not settled), not reached_end.
  bool t_end_is_cap = false;
  double output_interval = 0.0;  // s, spacing of the recorded points
  // Stop once |h - h_eq| <= settle_tolerance |h0 - h_eq| (needs h_eq). The inertial model,
  // whose state has a velocity, must also have tau |v| within that band: an overshooting
  // intruder passes h_eq fast and is not settled. The first-order models' h' is a function
  // of h, so the distance alone decides.
  std::optional<double> settle_tolerance;
  std::optional<double> bottom_depth;   // m, stop when h reaches the layer bottom
  bool stop_at_full_immersion = false;  // else full immersion is recorded and passed
};

// The most output points a schedule may ask for, t_end / output_interval: beyond it the
// recorded trajectory (three doubles a point) would not fit in memory, and far beyond it the
// count would overflow a long.
inline constexpr double max_schedule_points = 1e8;

// Throws ConfigError unless 0 <= t_end < inf, 0 < output_interval < inf, h0 finite and
// t_end / output_interval <= max_schedule_points: what every integrator checks before it starts.
void check_schedule(const Schedule& s);

enum class IntegrationStatus { reached_end, time_cap, settled, reached_bottom, fully_immersed, step_limit, failed };
inline constexpr auto status_names = make_names(
    std::pair{IntegrationStatus::reached_end, "reached_end"}, std::pair{IntegrationStatus::time_cap, "time_cap"},
    std::pair{IntegrationStatus::settled, "settled"}, std::pair{IntegrationStatus::reached_bottom, "reached_bottom"},
    std::pair{IntegrationStatus::fully_immersed, "fully_immersed"},
    std::pair{IntegrationStatus::step_limit, "step_limit"}, std::pair{IntegrationStatus::failed, "failed"});

// time_cap is a success: the integration is correct up to the cap, which the report states.
inline bool is_success(IntegrationStatus s) {
  return s != IntegrationStatus::step_limit && s != IntegrationStatus::failed;
}

struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;
  long jac_evals = 0;
  long error_test_failures = 0;
  long nonlinear_failures = 0;
};

struct IntegrationResult {
  std::vector<double> t, h, v;                                  // s, m, m/s at the output points (and the stop time)
  IntegrationStatus status = IntegrationStatus::failed;         // reached_end or time_cap: no event
  double t_reached = 0.0;                                       // s
  std::optional<double> t_settled, t_full_immersion, t_bottom;  // s, events met
  IntegratorStats stats;
  std::string message;  // why it failed, when it did

  void clear();  // keeps the capacity: reuse one result across trajectories
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  // Whether this integrator can solve `problem` on `schedule`; if not, why (for messages).
  // The default, for the general-purpose integrators: every model, but the linear one only
  // about an isostatic equilibrium (it is linearized there).
  [[nodiscard]] virtual bool supports(const SinkingProblem& problem, const Schedule& schedule, std::string* why) const;
  // Integrates into `out`, reusing its storage and the integrator's own workspace.
  virtual void integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) = 0;

  IntegrationResult integrate(const SinkingProblem& problem, const Schedule& schedule) {
    IntegrationResult r;
    integrate(problem, schedule, r);
    return r;
  }

 protected:
  // What every integrate() does first: clears `out`, checks the schedule (check_schedule),
  // and throws ConfigError on "--integrator <name>" with the reason where supports() refuses.
  void begin(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) const;
};

// What kind of solution an integrator gives: what the report's cost line, the ladder's bounds
// (which hold for a closed form or an adaptive method) and a record's restarts depend on.
enum class Method {
  closed_form,       // h(t) evaluated at each point, no steps
  exact_overdamped,  // the overdamped travel time inverted at each point
  adaptive,          // an error-controlled ODE method at rtol, atol
  fixed_step,        // an ODE method at solver.fixed_step, no error control
};

struct IntegratorEntry {
  std::string_view name;
  std::string_view description;
  Method method;
  std::unique_ptr<Integrator> (*make)(const IntegratorOptions&);
};

std::span<const IntegratorEntry> integrator_registry();
// The registered names, "cvode-bdf | closed-form": the one list every message and help text
// quotes (options that also take "auto" prefix it).
std::string integrator_choices();
// Throws ConfigError naming `key` and the registered names when `name` is unknown.
std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& opts,
                                            const std::string& key = "--integrator");
const IntegratorEntry* find_integrator(std::string_view name);

// Absolute tolerance on h (m) for a problem: options.atol, or rtol x the intruder height.
double absolute_tolerance(const IntegratorOptions& opts, const SinkingProblem& problem);

}  // namespace liquefy::sinking
