// The integrator registry: one row per integrator. The CLI (--integrator,
// --list-integrators), the charts and the tests all read this table.
#include <algorithm>
#include <array>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/cvode_integrator.hpp"

namespace liquefy::sinking {
namespace {

template <class T>
std::unique_ptr<Integrator> make(const IntegratorOptions& o) {
  return std::make_unique<T>(o);
}

constexpr std::array<IntegratorEntry, 2> registry{{
    {"cvode-bdf", "SUNDIALS CVODE, BDF orders 1-5, Newton with dense direct solver and analytic Jacobian",
     &make<CvodeIntegrator>},
    {"closed-form", "exact solution of the linear model (and of the box footing, where V_im is linear)",
     &make<ClosedFormIntegrator>},
}};

}  // namespace

std::span<const IntegratorEntry> integrator_registry() { return registry; }

const IntegratorEntry* find_integrator(std::string_view name) {
  const auto it = std::find_if(registry.begin(), registry.end(),
                               [&](const IntegratorEntry& e) { return e.name == name; });
  return it == registry.end() ? nullptr : &*it;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& opts,
                                            const std::string& key) {
  const IntegratorEntry* e = find_integrator(name);
  if (!e) {
    std::string names;
    for (const auto& r : registry) names += (names.empty() ? "" : " | ") + std::string(r.name);
    throw ConfigError("", key, "= '" + std::string(name) + "' is not an integrator: one of " + names);
  }
  return e->make(opts);
}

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

std::vector<std::string> IntegratorOptions::problems() const {
  std::vector<std::string> out;
  if (!(rtol > 0.0 && rtol < 1.0)) out.push_back("rtol = " + fmt(rtol) + " violates 0 < rtol < 1");
  if (!(atol >= 0.0)) out.push_back("atol = " + fmt(atol) + " violates atol >= 0");
  if (max_steps < 1) out.push_back("max_steps = " + std::to_string(max_steps) + " violates max_steps >= 1");
  return out;
}

void check_schedule(const Schedule& s) {
  std::vector<ConfigProblem> ps;
  if (!(s.t_end >= 0.0 && std::isfinite(s.t_end))) ps.push_back({"", "schedule.t_end", "= " + fmt(s.t_end) + " violates 0 <= t_end < inf"});
  if (!(s.output_interval > 0.0 && std::isfinite(s.output_interval)))
    ps.push_back({"", "schedule.output_interval", "= " + fmt(s.output_interval) + " violates 0 < output_interval < inf"});
  if (!std::isfinite(s.h0)) ps.push_back({"", "schedule.h0", "is not finite"});
  if (!ps.empty()) throw ConfigError(std::move(ps));
}

double absolute_tolerance(const IntegratorOptions& opts, const SinkingProblem& problem) {
  return opts.atol > 0.0 ? opts.atol : opts.rtol * physics::shape_height(problem.p.shape);
}

}  // namespace liquefy::sinking
