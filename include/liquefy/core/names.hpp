// Enum <-> name tables: one checked-in table per enum, so the CLI, the file formats and
// the tests spell every choice the same way.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace liquefy {

template <class E, std::size_t N>
struct NameTable {
  std::array<std::pair<E, std::string_view>, N> entries;

  [[nodiscard]] constexpr std::string_view name(E e) const {
    for (const auto& [value, text] : entries)
      if (value == e) return text;
    return "?";
  }
  [[nodiscard]] constexpr std::optional<E> parse(std::string_view text) const {
    for (const auto& [value, t] : entries)
      if (t == text) return value;
    return std::nullopt;
  }
  // "a | b | c", for messages that list the allowed values.
  [[nodiscard]] std::string choices() const {
    std::string out;
    for (const auto& [value, t] : entries) {
      if (!out.empty()) out += " | ";
      out += t;
    }
    return out;
  }
};

template <class E, class... T>
constexpr auto make_names(std::pair<E, T>... pairs) {
  return NameTable<E, sizeof...(T)>{{std::pair<E, std::string_view>{pairs.first, pairs.second}...}};
}

}  // namespace liquefy
