// "Did you mean": the allowed name nearest a mistyped one, for messages about unknown keys,
// flags and commands.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace liquefy {

// Edits (insertions, deletions, substitutions, swaps of neighbours) turning `a` into `b`:
// the optimal-string-alignment distance, so "porosty" is 1 from "porosity", "fiction" 1
// from "friction" and "frequnecy" 1 from "frequency".
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate nearest `word`, if it is near enough to be what was meant: at most 1 edit for
// words of up to 4 characters, 2 up to 8, 3 beyond; and the only one at that distance (a tie
// suggests nothing rather than a guess).
[[nodiscard]] std::optional<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)", or "" when nothing is near: to append to a message.
[[nodiscard]] std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace liquefy
