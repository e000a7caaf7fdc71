// The core the two TOML formats' readers share (scenes, scene_reader.cpp; calibrations,
// calibration.cpp): parsing with the file:line:col of a syntax error, and typed,
// range-checked getters that collect every problem, each naming file:line:col (or the flag
// that set the key) and the key, instead of throwing at the first. Internal to io.
#pragma once

#include <toml++/toml.h>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_keys.hpp"

namespace liquefy::io {

// The text as TOML; throws ConfigError at the syntax error's source:line:col.
toml::table parse_toml(std::string_view text, const std::string& source);

// "a string", "an integer", ...: what a node holds, for "got ..." in a message.
std::string type_name(const toml::node& n);

class TomlReader {
 public:
  // `overridden`: "table.key" (or "table") -> the flag that set it, said in place of a line.
  // `says_found_type`: whether a value of the wrong type is answered with what was expected
  // and found; the calibration's messages never said it, and its tests and fuzz seeds pin them.
  explicit TomlReader(std::string file, std::map<std::string, std::string> overridden = {}, bool says_found_type = true)
      : file_(std::move(file)), overridden_(std::move(overridden)), says_found_type_(says_found_type) {}

  std::vector<ConfigProblem> problems;

  void problem(const toml::node* n, const std::string& key, std::string message) {
    problems.push_back({where(n, key), key, std::move(message)});
  }
  [[nodiscard]] std::string where(const toml::node* n, const std::string& key) const;
  [[nodiscard]] const toml::node* node(const toml::table* t, std::string_view key) const {
    return t ? t->get(key) : nullptr;
  }

  // Each key of `t` not in `keys` is a problem keyed prefix + key: "is not a known WHAT: one
  // of ..." with the nearest name.
  void allow_only(const toml::table& t, const std::string& prefix, const std::set<std::string>& keys,
                  const std::string& what);
  // `full` (the key's name in messages, "drag.constant") as a number (a TOML float or
  // integer) inside `range`, `range_text` the range in words; nothing if it is absent, of
  // another type or out of range (the last two a problem, and the first if `required`).
  std::optional<double> number(const toml::table* t, const std::string& full, std::string_view key, const Range& range,
                               const std::string& range_text, bool required, std::string_view unit);
  // `expected` says what it must be: "a string", "one of a | b".
  std::optional<std::string> string(const toml::table* t, const std::string& full, std::string_view key, bool required,
                                    const std::string& expected);

 private:
  std::string file_;
  std::map<std::string, std::string> overridden_;
  bool says_found_type_;
};

}  // namespace liquefy::io
