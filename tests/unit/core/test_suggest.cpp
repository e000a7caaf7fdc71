// "Did you mean": distances counted by hand, and the rules that keep a guess from misleading.
#include <gtest/gtest.h>

#include "liquefy/core/suggest.hpp"

using namespace liquefy;

TEST(Suggest, EditDistanceByHand) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "ab"), 2u);
  EXPECT_EQ(edit_distance("porosty", "porosity"), 1u);     // one insertion
  EXPECT_EQ(edit_distance("frequnecy", "frequency"), 1u);  // one swap of neighbours
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);       // the textbook case: 2 substitutions, 1 insertion
  EXPECT_EQ(edit_distance("ca", "abc"), 3u);               // optimal string alignment: no edit of a swapped pair
  EXPECT_EQ(edit_distance("--outt", "--out"), 1u);
}

TEST(Suggest, NearestOnlyWhenCloseAndUnique) {
  const std::vector<std::string> keys{"porosity", "friction", "grain_density", "fluid_density"};
  EXPECT_EQ(nearest("porosty", keys), "porosity");
  EXPECT_EQ(nearest("fiction", keys), "friction");
  EXPECT_EQ(nearest("grain_densty", keys), "grain_density");
  EXPECT_FALSE(nearest("colour", keys));  // nothing near
  // Short words allow one edit only: "xy" is 2 from "ab", not a suggestion.
  EXPECT_FALSE(nearest("xy", {"ab"}));
  EXPECT_EQ(nearest("ac", {"ab"}), "ab");
  // A tie suggests nothing rather than a guess.
  EXPECT_FALSE(nearest("cat", {"bat", "hat"}));
  EXPECT_EQ(did_you_mean("porosty", keys), " (did you mean 'porosity'?)");
  EXPECT_EQ(did_you_mean("colour", keys), "");
}
