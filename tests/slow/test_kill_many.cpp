// A few dozen SIGKILLs at pseudo-random moments into `liquefy dem --checkpoint` and
// `liquefy sweep` (the default suite runs a handful): see tests/cli/kill_resume.hpp.
#include "../cli/kill_resume.hpp"

TEST(KillSlow, ADemRunKilledThirtyTimesLeavesOnlyCompleteFilesAndResumesBitForBit) {
  liquefy::test::kill::dem_killed_at_random_moments("many", 30);
}

TEST(KillSlow, ASweepKilledThirtyTimesLosesAndRedoesNothingFinished) {
  liquefy::test::kill::sweep_killed_at_random_moments("many", 30);
}
