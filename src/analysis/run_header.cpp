#include "liquefy/analysis/run_header.hpp"

#include <cmath>

namespace liquefy::analysis {

std::string RunHeader::where(const std::string& key) const {
  const auto it = lines.find(key);
  return it == lines.end() ? source : source + ":" + std::to_string(it->second);
}

ConfigProblem RunHeader::missing(const std::string& key, const std::string& need) const {
  return {source, key, "is missing from the header (a '# section: key = value' line; " + need + ")"};
}

bool shorter_than_a_period(double shaken_s, double frequency_hz) {
  if (!(frequency_hz > 0.0) || !std::isfinite(frequency_hz)) return false;  // no period to compare with
  return shaken_s * frequency_hz < 1.0 - 1e-9;
}

}  // namespace liquefy::analysis
