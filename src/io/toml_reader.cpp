#include "toml_reader.hpp"

#include "liquefy/core/suggest.hpp"

namespace liquefy::io {

toml::table parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column), "",
                      "malformed TOML: " + std::string(e.description()));
  }
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

std::string TomlReader::where(const toml::node* n, const std::string& key) const {
  if (auto it = overridden_.find(key); it != overridden_.end()) return it->second;
  // A node without a place in the file (line 0) came from an override: file:0:0 would
  // point nowhere.
  if (!n || n->source().begin.line == 0) return file_;
  const auto& b = n->source().begin;
  return file_ + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
}

void TomlReader::allow_only(const toml::table& t, const std::string& prefix, const std::set<std::string>& keys,
                            const std::string& what) {
  std::string list;
  for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
  for (const auto& [k, v] : t)
    if (!keys.count(std::string(k.str())))
      problem(&v, prefix + std::string(k.str()),
              "is not a known " + what + ": one of " + list + did_you_mean(k.str(), {keys.begin(), keys.end()}));
}

std::optional<double> TomlReader::number(const toml::table* t, const std::string& full, std::string_view key,
                                         const Range& range, const std::string& range_text, bool required,
                                         std::string_view unit) {
  const toml::node* n = node(t, key);
  if (!n) {
    if (required) problem(nullptr, full, "is missing (" + std::string(unit) + ", " + range_text + ")");
    return std::nullopt;
  }
  double x = 0.0;
  if (auto f = n->as_floating_point())
    x = f->get();
  else if (auto i = n->as_integer())
    x = static_cast<double>(i->get());
  else {
    problem(n, full,
            "must be a number (" + std::string(unit) + ")" + (says_found_type_ ? ", got " + type_name(*n) : ""));
    return std::nullopt;
  }
  if (!range.contains(x)) {
    problem(n, full, "= " + fmt(x) + " violates " + range_text);
    return std::nullopt;
  }
  return x;
}

std::optional<std::string> TomlReader::string(const toml::table* t, const std::string& full, std::string_view key,
                                              bool required, const std::string& expected) {
  const toml::node* n = node(t, key);
  if (!n) {
    if (required) problem(nullptr, full, "is missing (" + expected + ")");
    return std::nullopt;
  }
  if (auto s = n->as_string()) return s->get();
  problem(n, full,
          "must be a string" + (says_found_type_ ? " (" + expected + "), got " + type_name(*n) : std::string()));
  return std::nullopt;
}

}  // namespace liquefy::io
