// The key table (io/scene_keys.hpp) that drives the scene reader, `--set`, the batch columns
// and the README: its entries are consistent with themselves, and the README's "Scene files"
// table names every key and no other, so a key added to the code and not documented fails.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <variant>

#include "liquefy/io/scene_keys.hpp"
#include "liquefy/io/scene_reader.hpp"

namespace {

using namespace liquefy::io;

std::string name(const KeyInfo& k) { return std::string(k.table) + "." + std::string(k.key); }

// The keys the first column of the README's "Scene files" table names: `table.key` starts a
// row's table; a bare `key` after it is a key of the same table (`drag.pgv_exponent`,
// `pgv_reference`).
std::set<std::string> readme_keys() {
  std::ifstream in(std::string(LIQUEFY_SOURCE_DIR) + "/README.md");
  std::set<std::string> keys;
  bool in_section = false;
  const std::regex code("`([a-z_]+)(?:\\.([a-z_0-9]+))?`");
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("#", 0) == 0) in_section = l == "### Scene files";
    if (!in_section || l.rfind("| `", 0) != 0) continue;
    const std::string first = l.substr(1, l.find('|', 1) - 1);
    std::string table;
    for (auto it = std::sregex_iterator(first.begin(), first.end(), code); it != std::sregex_iterator(); ++it) {
      if ((*it)[2].matched) table = (*it)[1];
      keys.insert(table + "." + ((*it)[2].matched ? (*it)[2].str() : (*it)[1].str()));
    }
  }
  return keys;
}

}  // namespace

TEST(SceneKeys, TheReadmeTableNamesEveryKeyAndNoOther) {
  const auto documented = readme_keys();
  ASSERT_GE(documented.size(), 40u) << "the README's Scene files table was not found";
  std::set<std::string> keys;
  for (const KeyInfo* k : all_keys()) {
    keys.insert(name(*k));
    EXPECT_TRUE(documented.count(name(*k)))
        << name(*k) << " is a scene key the README's Scene files table does not list";
  }
  for (const auto& d : documented)
    EXPECT_TRUE(keys.count(d)) << d << " is in the README's Scene files table, not a scene key";
}

// A setter's argument is the key's type, so the reader reads each key as what it stores.
TEST(SceneKeys, EachSetterTakesItsKeysType) {
  const auto check = [](const auto& keys) {
    for (const auto& k : keys) {
      const std::size_t want = k.type == KeyType::number    ? 1
                               : k.type == KeyType::integer ? 2
                               : k.type == KeyType::boolean ? 3
                                                            : 0;
      EXPECT_TRUE(k.set.index() == 0 || k.set.index() == want) << name(k);
      EXPECT_TRUE(k.type != KeyType::string || k.set.index() == 0) << name(k) << ": strings are read by hand";
    }
  };
  check(scene_keys());
  check(solver_keys());
  check(dem_keys());
  // [solver] and [dem] are read by their setters alone, but for the two names.
  for (const auto& k : solver_keys()) EXPECT_TRUE(k.set.index() != 0 || k.type == KeyType::string) << name(k);
  for (const auto& k : dem_keys()) EXPECT_NE(k.set.index(), 0u) << name(k);
}

// Every batch column sets its key through the table, but the four the batch maps itself.
TEST(SceneKeys, BatchColumnsAreKeysWithSetters) {
  const std::set<std::string> by_hand = {"intruder.immersed_fraction", "intruder.initial_depth", "shaking.record",
                                         "shaking.target_pga"};
  for (const auto& k : scene_keys())
    EXPECT_TRUE(!k.batch || (k.set.index() == 0) == (by_hand.count(name(k)) == 1)) << name(k);
}

TEST(SceneKeys, KeyNamesAreUniqueAndEachTableIsKnown) {
  std::set<std::string> seen;
  const auto tables = key_tables();
  EXPECT_EQ(std::vector<std::string_view>(tables.begin(), tables.end()),
            (std::vector<std::string_view>{"medium", "intruder", "shaking", "drag", "solver", "dem"}));
  for (const KeyInfo* k : all_keys()) {
    EXPECT_TRUE(seen.insert(name(*k)).second) << name(*k) << " is listed twice";
    EXPECT_EQ(find_key(k->table, k->key), k) << name(*k);
    EXPECT_TRUE(k->instead_of.empty() || find_key(k->table, k->instead_of)) << name(*k);
    EXPECT_TRUE(k->only_with.empty() || find_key(k->table, k->only_with)) << name(*k);
  }
  EXPECT_EQ(find_key("medium", "nothing"), nullptr);
}

// The setters reach their fields: a [dem] and [solver] key set with --set is the loaded value.
TEST(SceneKeys, SolverAndDemSettersStoreTheirValues) {
  const std::string scene = R"(
[medium]
grain_density = 2650.0
porosity = 0.4
friction = 0.6
[intruder]
shape = "disc"
radius = 0.012
density = 2000.0
[dem]
)";
  const auto s =
      parse_scene(scene, "scene.toml",
                  {"dem.count=321", "dem.seed=9007199254740993", "dem.stiffness=12345", "dem.floor_moves=false",
                   "dem.thickness=0.0003", "solver.rtol=1e-6", "solver.max_steps=777", "solver.output_points=55"});
  ASSERT_TRUE(s.dem);
  EXPECT_EQ(s.dem->count, 321);
  EXPECT_EQ(s.dem->seed, 9007199254740993ull) << "an integer is stored as read, not through a double";
  EXPECT_EQ(s.dem->stiffness, 12345.0);
  EXPECT_FALSE(s.dem->floor_moves);
  EXPECT_EQ(s.dem->thickness, 0.0003);
  EXPECT_EQ(s.solver.integrator_options.rtol, 1e-6);
  EXPECT_EQ(s.solver.integrator_options.max_steps, 777);
  EXPECT_EQ(s.solver.output_points, 55);
}

// The fuzzer's dictionary (tests/fuzz/fuzz_scene.dict) holds every key name, so its
// mutations reach every key's checks, not only those someone remembered to list.
TEST(SceneKeys, TheFuzzDictionaryNamesEveryKey) {
  std::ifstream in(std::string(LIQUEFY_SOURCE_DIR) + "/tests/fuzz/fuzz_scene.dict");
  std::set<std::string> entries;
  for (std::string l; std::getline(in, l);) entries.insert(l);
  ASSERT_FALSE(entries.empty()) << "tests/fuzz/fuzz_scene.dict was not found";
  for (const KeyInfo* k : all_keys())
    EXPECT_TRUE(entries.count("\"" + std::string(k->key) + "\"")) << k->key << " is not in tests/fuzz/fuzz_scene.dict";
  for (const auto t : key_tables()) EXPECT_TRUE(entries.count("\"[" + std::string(t) + "]\"")) << t;
}
