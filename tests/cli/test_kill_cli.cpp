// A handful of SIGKILLs at pseudo-random moments into `liquefy dem --checkpoint` and
// `liquefy sweep` (the few dozen run under the `slow` label): see kill_resume.hpp.
#include "kill_resume.hpp"

TEST(KillCli, ADemRunKilledAtRandomMomentsLeavesOnlyCompleteFilesAndResumesBitForBit) {
  liquefy::test::kill::dem_killed_at_random_moments("few", 3);
}

TEST(KillCli, ASweepKilledAtRandomMomentsLosesAndRedoesNothingFinished) {
  liquefy::test::kill::sweep_killed_at_random_moments("few", 2);
}
