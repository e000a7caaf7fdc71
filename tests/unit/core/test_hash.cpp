// FNV-1a 64 against the published test vectors of its authors (Fowler, Noll, Vo; the
// "FNV-1a 64" column of their test suite), and the keys built on it.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "liquefy/core/hash.hpp"
#include "liquefy/dem/bed.hpp"

using liquefy::Fnv1a;

TEST(Fnv1a, PublishedVectors) {
  EXPECT_EQ(Fnv1a().digest(), 0xcbf29ce484222325ULL);  // the empty string: the offset basis
  EXPECT_EQ(Fnv1a().text("a").digest(), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a().text("foobar").digest(), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, ChunksAndContinuationEqualOnePass) {
  const std::string s = "liquefy: one hash for every key";
  const auto whole = Fnv1a().text(s).digest();
  EXPECT_EQ(Fnv1a().text(s.substr(0, 7)).text(s.substr(7)).digest(), whole);
  EXPECT_EQ(Fnv1a(Fnv1a().text(s.substr(0, 12)).digest()).text(s.substr(12)).digest(), whole);
  EXPECT_EQ(Fnv1a().bytes(s.data(), s.size()).digest(), whole);
  const double x = 0.1;
  unsigned char b[sizeof x];
  std::memcpy(b, &x, sizeof x);
  EXPECT_EQ(Fnv1a().value(x).digest(), Fnv1a().bytes(b, sizeof b).digest());
}

// Packed beds and checkpoints are stored under these keys (in the user's cache and in sweep
// directories). A change of either value makes every stored bed and checkpoint foreign: it
// must come with a reason (dem::contact_scheme_version exists for the engine's). The values
// were those of liquefy 0.1.0 with contact scheme 2, before the hash got its one owner.
TEST(Fnv1a, DemKeysOfTheDefaultSceneAreStable) {
  const liquefy::dem::DemScene s;
  EXPECT_EQ(s.bed_key(), 0xa634d6d14878b4c8ULL);
  EXPECT_EQ(s.run_key(), 0x9ff4069a93fde4ecULL);
}
