// The integrator registry: one row per integrator. The CLI (--integrator,
// --list-integrators), the charts and the tests all read this table.
#include <algorithm>
#include <array>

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

std::string integrator_choices() {
  std::string names;
  for (const auto& r : registry) names.append(names.empty() ? "" : " | ").append(r.name);
  return names;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& opts,
                                            const std::string& key) {
  const IntegratorEntry* e = find_integrator(name);
  if (!e) throw ConfigError("", key, "= '" + std::string(name) + "' is not an integrator: one of " + integrator_choices());
  return e->make(opts);
}

}  // namespace liquefy::sinking
