// `liquefy sweep ... --sbatch N`: the Slurm job-array script of the same sweep. Checked
// without Slurm: its #SBATCH lines, bash's syntax check, and each array task's runs (the
// script with --list, SLURM_ARRAY_TASK_ID set) covering the sweep's runs exactly once.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "run_binary.hpp"

namespace {

using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::RunResult;
using liquefy::test::slurp;
using liquefy::test::TempDir;

// `sh_command` through the shell in /, stdout and stderr captured.
RunResult run_shell(const TempDir& d, const std::string& sh_command) {
  const std::string out = d / "sh.out", err = d / "sh.err";
  const int status = std::system(("cd / && " + sh_command + " >'" + out + "' 2>'" + err + "' </dev/null").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// Run names of a `sweep --list` (lines after the count line).
std::multiset<std::string> listed_runs(const std::string& list) {
  std::multiset<std::string> runs;
  std::istringstream in(list);
  std::string line;
  std::getline(in, line);  // "N of M runs (...)"
  while (std::getline(in, line))
    if (!line.empty()) runs.insert(line.substr(0, line.find(' ')));
  return runs;
}

std::string sweep(const TempDir& d) {
  return "sweep models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --gamma 0.05,0.1,0.2 "
         "--frequency 12 --duration 0.01 --medium both --jobs 2 --out '" +
         d / "runs" + "'";
}

TEST(SweepSbatchCli, TheScriptIsAJobArrayWhoseTasksCoverTheSweepOnce) {
  TempDir d("sbatch_cli");
  const auto r = run_liquefy(sweep(d) + " --sbatch 4");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string& s = r.out;
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u) << s;
  EXPECT_TRUE(has(s, "sweep of 6 runs as a Slurm job array of 4 tasks")) << s;
  EXPECT_TRUE(has(s, "\n#SBATCH --array=1-4\n")) << s;
  EXPECT_TRUE(has(s, "\n#SBATCH --cpus-per-task=2\n")) << s;
  EXPECT_TRUE(has(s, "'" LIQUEFY_SOURCE_DIR "/models/paper_dem.toml' --set 'dem.count=120' --set 'dem.box_width=0.05'"))
      << s;
  EXPECT_TRUE(has(s, "--out '" + d / "runs" + "'")) << s;
  EXPECT_TRUE(has(s, "--jobs \"${SLURM_CPUS_PER_TASK:-2}\" --no-progress")) << s;
  EXPECT_TRUE(has(s, "--shard \"${SLURM_ARRAY_TASK_ID:?not a Slurm array task}/4\" \"$@\"\n")) << s;
  EXPECT_FALSE(has(s, "--sbatch")) << s;
  EXPECT_FALSE(std::filesystem::exists(d / "runs")) << "--sbatch runs nothing";
  const std::string script = d / "job.sh";
  std::ofstream(script) << s;
  const auto syntax = run_shell(d, "bash -n '" + script + "'");
  EXPECT_EQ(syntax.code, 0) << syntax.err;

  // Each task's runs, from another directory (paths are absolute): every run exactly once.
  const auto all = run_liquefy(sweep(d) + " --list");
  ASSERT_EQ(all.code, 0) << all.err;
  ASSERT_EQ(listed_runs(all.out).size(), 6u) << all.out;
  std::multiset<std::string> tasks;
  for (int i = 1; i <= 4; ++i) {
    const auto t = run_shell(d, "SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash '" + script + "' --list");
    ASSERT_EQ(t.code, 0) << t.err;
    const auto runs = listed_runs(t.out);
    EXPECT_FALSE(runs.empty()) << "task " << i << ": " << t.out;
    tasks.insert(runs.begin(), runs.end());
  }
  EXPECT_EQ(tasks, listed_runs(all.out));
  // Outside an array task the script refuses to run the whole sweep.
  const auto bare = run_shell(d, "env -u SLURM_ARRAY_TASK_ID bash '" + script + "' --list");
  EXPECT_NE(bare.code, 0);
  EXPECT_TRUE(has(bare.err, "not a Slurm array task")) << bare.err;
}

TEST(SweepSbatchCli, BadTaskCountsAndShardNameTheFlagAndExit2) {
  TempDir d("sbatch_bad_cli");
  for (const char* n : {"0", "7"}) {
    const auto r = run_liquefy(sweep(d) + " --sbatch " + n);
    EXPECT_EQ(r.code, 2) << n;
    EXPECT_TRUE(has(r.err, std::string("--sbatch = ") + n + " violates 1 <= tasks <= 6")) << r.err;
  }
  const auto r = run_liquefy(sweep(d) + " --sbatch 2 --shard 1/2");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--sbatch and --shard")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
