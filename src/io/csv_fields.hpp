// Field splitting and number parsing shared by the readers of delimited text (trajectories, ground-motion
// records): one definition of what a field is, so the two read a line alike. Internal to io.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace liquefy::io::fields {

// s without leading and trailing blanks and tabs.
inline std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

// The trimmed fields of s between the separators (an empty s gives one empty field).
inline std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const auto at = s.find(sep, start);
    out.push_back(trim(s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start)));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

// A finite number filling the whole field (x gets it), or why not, worded to follow the
// field's name in a message ("t_s = 'x' is not a number").
inline std::optional<std::string> parse_number(std::string_view field, double& x) {
  if (field.empty()) return "is empty (a number is required)";
  const std::string s(field);
  char* end = nullptr;
  errno = 0;
  x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return "= '" + s + "' is not a number";
  if (!std::isfinite(x) || errno == ERANGE) return "= " + s + " is not finite (NaN and inf are not allowed)";
  return std::nullopt;
}

}  // namespace liquefy::io::fields
