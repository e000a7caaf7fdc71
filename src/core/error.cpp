#include "liquefy/core/error.hpp"

#include <cstdio>
#include <limits>

namespace liquefy {
namespace {

std::string join(const std::vector<ConfigProblem>& problems) {
  std::string out;
  for (const auto& p : problems) {
    if (!out.empty()) out += '\n';
    out += p.str();
  }
  return out;
}

}  // namespace

std::string ConfigProblem::str() const {
  std::string out;
  // append() rather than operator+: GCC 12 warns falsely (-Wrestrict) on the latter.
  if (!where.empty()) out.append(where).append(": ");
  if (!key.empty()) out.append(key).append(" ");
  out.append(message);
  return out;
}

Problems prefixed(Problems problems, const std::string& prefix, const std::string& where) {
  for (auto& p : problems) {
    p.key.insert(0, prefix);
    if (p.where.empty()) p.where = where;
  }
  return problems;
}

ConfigError::ConfigError(std::vector<ConfigProblem> problems) : Error(join(problems)), problems_(std::move(problems)) {}

ConfigError::ConfigError(std::string where, std::string key, std::string message)
    : ConfigError(std::vector<ConfigProblem>{{std::move(where), std::move(key), std::move(message)}}) {}

static std::string numerical_message(const std::string& solver, const std::string& call, const std::string& flag,
                                     const double* t, const std::string& detail) {
  std::string m = solver + ": " + call + " returned " + flag;
  if (t) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", *t);
    m.append(" at t = ").append(buf).append(" s");
  }
  if (!detail.empty()) m += " (" + detail + ")";
  return m;
}

NumericalError::NumericalError(std::string solver, std::string call, std::string flag, double t_reached,
                               const std::string& detail)
    : Error(numerical_message(solver, call, flag, &t_reached, detail)), t_reached_(t_reached) {}

NumericalError::NumericalError(const std::string& solver, const std::string& call, const std::string& flag,
                               const std::string& detail)
    : Error(numerical_message(solver, call, flag, nullptr, detail)),
      t_reached_(std::numeric_limits<double>::quiet_NaN()) {}

IoError::IoError(const std::string& path, const std::string& message) : Error(path + ": " + message) {}

}  // namespace liquefy
