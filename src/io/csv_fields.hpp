// Field splitting shared by the readers of delimited text (trajectories, ground-motion
// records): one definition of what a field is, so the two read a line alike. Internal to io.
#pragma once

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

}  // namespace liquefy::io::fields
