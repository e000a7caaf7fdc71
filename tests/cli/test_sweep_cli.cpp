// `liquefy sweep` through the real binary on a tiny bed: the grid, the index, shards merging
// into one directory, resuming a killed sweep without losing or redoing finished runs, and
// refusing runs of another sweep.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

// 120 grains in a 5 cm box (packs in about a second); a bed cache per test directory.
struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("sweep_cli_" + name) {}
  [[nodiscard]] std::string small() const {
    return "models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress --bed-cache '" +
           (path / "cache").string() + "'";
  }
};

using liquefy::test::has;

std::vector<std::string> data_rows(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("run,", 0) != 0) rows.push_back(line);
  return rows;
}

// The finished runs in a directory: file name -> content.
std::map<std::string, std::string> finished(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".csv" && e.path().filename() != "index.csv")
      out[e.path().filename().string()] = slurp(e.path().string());
  return out;
}

TEST(SweepCli, RunsTheGridAndIndexesEveryRun) {
  Dir d("grid");
  const auto r =
      run_liquefy("sweep " + d.small() + " --gamma 0.05,0.2 --frequency 12 --medium both --duration 0.02 --out '" +
                  d / "runs" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"finished\": 4")) << r.out;
  const auto index = slurp(d / "runs/index.csv");
  EXPECT_TRUE(has(index, "\nrun,file,saturated,gamma,amplitude_m,frequency_Hz,pgv_m_s,duration_s,status,regime,"));
  const auto rows = data_rows(index);
  ASSERT_EQ(rows.size(), 4u) << index;
  std::set<std::string> names;
  for (const auto& row : rows) {
    names.insert(row.substr(0, row.find(',')));
    // Finished, not unstable; 0.02 s is a quarter of a 12 Hz period, so no regime either
    // (issue 13 item 8): too_short in both columns, never "rigid".
    EXPECT_TRUE(has(row, ",too_short,too_short,")) << row;
  }
  EXPECT_EQ(names, (std::set<std::string>{"dry_g0.05_f12", "dry_g0.2_f12", "sat_g0.05_f12", "sat_g0.2_f12"}));
  // Each run is a complete trajectory: 0.02 s at one row per ms.
  EXPECT_EQ(data_rows(slurp(d / "runs/sat_g0.2_f12.csv")).size(), 22u);  // column line + 21 rows
  EXPECT_TRUE(has(slurp(d / "runs/dry_g0.2_f12.csv"), "saturated = false"));
}

TEST(SweepCli, ShardsOfOneSweepMergeIntoOneIndex) {
  Dir d("shards");
  const std::string base =
      "sweep " + d.small() + " --gamma 0.05,0.1,0.2 --frequency 12 --duration 0.01 --out '" + d / "runs" + "'";
  const auto list = run_liquefy(base + " --shard 2/2 --list");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_TRUE(has(list.out, "1 of 3 runs")) << list.out;
  EXPECT_TRUE(has(list.out, "sat_g0.1_f12")) << list.out;
  for (const char* shard : {"1/2", "2/2"}) {
    const auto r = run_liquefy(base + " --shard " + shard);
    ASSERT_EQ(r.code, 0) << shard << r.err;
  }
  EXPECT_EQ(data_rows(slurp(d / "runs/index.csv")).size(), 3u);
}

TEST(SweepCli, AKilledSweepResumesLosingAndRedoingNothingFinished) {
  Dir d("resume");
  // Six runs one after the other, each a second or more; killed 0.2 s after the second one
  // finished (mid-way through the third, or between runs).
  const std::string args = "sweep " + d.small() + " --gamma 0.05,0.1,0.2 --frequency 12,18 --duration 0.1 --jobs 1 " +
                           "--checkpoint-every 0.2 --out '" + d / "runs" + "'";
  const std::string two_done = "[ $(ls \"" + d / "runs" + "\"/sat_*.csv 2>/dev/null | wc -l) -ge 2 ]";
  const auto killed = liquefy::test::run_killed_when(args, two_done, 0.2);
  ASSERT_NE(killed.code, 0) << "the sweep finished before it was killed: lengthen the runs";
  const auto before = finished(d.path / "runs");
  EXPECT_GE(before.size(), 2u);  // killed after the second run, not before
  for (const auto& [name, text] : before) EXPECT_TRUE(has(text, "# index: ")) << name << " is incomplete";
  const auto resumed = run_liquefy(args);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(has(resumed.err, std::to_string(before.size()) + " already done")) << resumed.err;
  const auto after = finished(d.path / "runs");
  EXPECT_EQ(after.size(), 6u);
  for (const auto& [name, text] : before) EXPECT_EQ(after.at(name), text) << name << " was rerun";
  EXPECT_EQ(data_rows(slurp(d / "runs/index.csv")).size(), 6u);
  EXPECT_TRUE(fs::is_empty(d.path / "runs" / "checkpoints"));
}

TEST(SweepCli, RunsOfAnotherSweepAreRefusedNotOverwritten) {
  Dir d("foreign");
  const std::string base = "sweep " + d.small() + " --gamma 0.1 --frequency 12 --out '" + d / "runs" + "'";
  ASSERT_EQ(run_liquefy(base + " --duration 0.01").code, 0);
  const auto old = slurp(d / "runs/sat_g0.1_f12.csv");
  const auto r = run_liquefy(base + " --duration 0.02");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "sat_g0.1_f12.csv")) << r.err;
  EXPECT_TRUE(has(r.err, "not a run of this sweep")) << r.err;
  EXPECT_EQ(slurp(d / "runs/sat_g0.1_f12.csv"), old);
}

// The index's rows as column name -> value.
std::vector<std::map<std::string, std::string>> index_table(const std::string& csv) {
  auto split = [](const std::string& line) {
    std::vector<std::string> out;
    std::istringstream in(line);
    for (std::string f; std::getline(in, f, ',');) out.push_back(f);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
  };
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (columns.empty()) {
      columns = split(line);
      continue;
    }
    const auto f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < columns.size() && i < f.size(); ++i) row[columns[i]] = f[i];
    if (f.size() != columns.size()) row["!fields"] = std::to_string(f.size());
    rows.push_back(row);
  }
  return rows;
}

TEST(SweepCli, SeedsRunEveryPointPerSeedOnItsOwnBedAndResume) {
  Dir d("seeds");
  const std::string args = "sweep " + d.small() +
                           " --set dem.seed=7 --gamma 0.05,0.2 --frequency 12 --seeds 2 --duration 0.01 --out '" +
                           d / "runs" + "'";
  const auto r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = index_table(slurp(d / "runs/index.csv"));
  ASSERT_EQ(rows.size(), 4u);
  std::set<std::pair<std::string, std::string>> pairs;  // (gamma, seed)
  for (const auto& row : rows) {
    EXPECT_EQ(row.count("!fields"), 0u) << row.at("run");
    pairs.insert({row.at("gamma"), row.at("seed")});
    EXPECT_EQ(row.at("run"), (row.at("gamma") == "0.05" ? "sat_g0.05_f12_s" : "sat_g0.2_f12_s") + row.at("seed"));
    // Each run's header names its realization's seed.
    EXPECT_TRUE(has(slurp(d / ("runs/" + row.at("file"))), "\n# seed: " + row.at("seed") + "\n")) << row.at("file");
  }
  EXPECT_EQ(pairs,
            (std::set<std::pair<std::string, std::string>>{{"0.05", "7"}, {"0.05", "8"}, {"0.2", "7"}, {"0.2", "8"}}));
  // A bed per seed, cached per seed: the two realizations start from different packings.
  const auto s7 = slurp(d / "runs/sat_g0.05_f12_s7.csv"), s8 = slurp(d / "runs/sat_g0.05_f12_s8.csv");
  auto bed_line = [](const std::string& text) {
    return text.substr(text.find("# bed: "), text.find('\n', text.find("# bed: ")) - text.find("# bed: "));
  };
  EXPECT_NE(bed_line(s7), bed_line(s8));
  std::size_t cached = 0;
  for (const auto& e : fs::recursive_directory_iterator(d.path / "cache")) cached += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(cached, 2u);

  // Restarted after one run is lost: the three finished (point, seed) runs are skipped.
  const auto before = finished(d.path / "runs");
  fs::remove(d.path / "runs/sat_g0.2_f12_s8.csv");
  const auto resumed = run_liquefy(args);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(has(resumed.err, "3 already done, 1 to run")) << resumed.err;
  const auto after = finished(d.path / "runs");
  ASSERT_EQ(after.size(), 4u);
  for (const auto& [name, text] : before)
    if (name != "sat_g0.2_f12_s8.csv") {
      EXPECT_EQ(after.at(name), text) << name << " was rerun";
    }
  EXPECT_EQ(index_table(slurp(d / "runs/index.csv")).size(), 4u);
}

TEST(SweepCli, ShardsSplitThePointSeedPairsExactlyOnce) {
  Dir d("seed_shards");
  const std::string base =
      "sweep " + d.small() + " --gamma 0.05,0.2 --frequency 12 --seeds 2 --duration 0.01 --out '" + d / "runs" + "'";
  std::multiset<std::string> listed;
  for (const char* shard : {"1/3", "2/3", "3/3"}) {
    const auto r = run_liquefy(base + " --list --shard " + shard);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(has(r.out, " of 4 runs")) << r.out;
    for (const auto& line : data_rows(r.out))
      if (line.rfind("sat_", 0) == 0) listed.insert(line.substr(0, line.find(' ')));
  }
  EXPECT_EQ(listed,
            (std::multiset<std::string>{"sat_g0.05_f12_s1", "sat_g0.05_f12_s2", "sat_g0.2_f12_s1", "sat_g0.2_f12_s2"}));
  // Two shards of a job array into one directory: the index has every pair once.
  for (const char* shard : {"1/2", "2/2"}) ASSERT_EQ(run_liquefy(base + " --shard " + shard).code, 0) << shard;
  std::set<std::string> runs;
  for (const auto& row : index_table(slurp(d / "runs/index.csv"))) runs.insert(row.at("run") + "|" + row.at("seed"));
  EXPECT_EQ(runs, (std::set<std::string>{"sat_g0.05_f12_s1|1", "sat_g0.05_f12_s2|2", "sat_g0.2_f12_s1|1",
                                         "sat_g0.2_f12_s2|2"}));
}

TEST(SweepCli, WithoutSeedsTheNamesAreTheGridsAndTheIndexRecordsTheScenesSeed) {
  Dir d("noseeds");
  ASSERT_EQ(run_liquefy("sweep " + d.small() + " --set dem.seed=3 --gamma 0.1 --frequency 12 --duration 0.01 --out '" +
                        d / "runs" + "'")
                .code,
            0);
  const auto rows = index_table(slurp(d / "runs/index.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("run"), "sat_g0.1_f12");
  EXPECT_EQ(rows[0].at("seed"), "3");
}

TEST(SweepCli, ARunFromBeforeTheSeedColumnIsIndexedWithItsHeadersSeed) {
  Dir d("oldrow");
  fs::create_directories(d.path / "runs");
  // A committed run of the reference sweep as it was written before the seed column: its
  // `# index:` line without the last field (not a point of this sweep, so not refused). The
  // index rebuilt by this sweep gives it its header's seed.
  {
    std::ifstream in(LIQUEFY_SOURCE_DIR "/fits/paper_dem/hl/sat_g0.1_f12_s1.csv");
    std::ofstream out(d.path / "runs/sat_g0.1_f12_s1.csv");
    bool cut = false;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("# index: ", 0) == 0 && line.size() > 2 && line.substr(line.size() - 2) == ",1")
        line.resize(line.size() - 2), cut = true;
      out << line << '\n';
    }
    ASSERT_TRUE(cut) << "the committed run's index line should end in its seed, 1";
  }
  ASSERT_EQ(
      run_liquefy("sweep " + d.small() + " --gamma 0.2 --frequency 12 --duration 0.01 --out '" + d / "runs" + "'").code,
      0);
  const auto rows = index_table(slurp(d / "runs/index.csv"));
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.count("!fields"), 0u) << row.at("run");
    EXPECT_EQ(row.at("seed"), "1") << row.at("run");
  }
}

TEST(SweepCli, BadSeedsNameTheFlagAndRangeAndExit2) {
  Dir d("badseeds");
  const std::string base =
      "sweep " + d.small() + " --out '" + d / "runs" + "' --duration 0.01 --gamma 0.1 --frequency 12";
  for (const char* bad : {"0", "1001", "-1", "2.5", "x", "''"}) {
    const auto r = run_liquefy(base + " --seeds " + bad);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "--seeds")) << bad << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "[1, 1000]")) << bad << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(d.path / "runs"));
}

TEST(SweepCli, BadFlagsNameTheFlagAndExit2) {
  Dir d("bad");
  const std::string base = "sweep " + d.small() + " --out '" + d / "runs" + "' --duration 0.01";
  struct Case {
    std::string flags, names;
  };
  for (const auto& c : std::vector<Case>{{"--gamma 0.1:0.5:log0 --frequency 12", "--gamma"},
                                         {"--gamma 0.1 --amplitude 0.001 --frequency 12", "--gamma"},
                                         {"--gamma 0.1 --frequency 0", "--frequency"},
                                         {"--gamma 0.1 --frequency 12 --shard 3/2", "--shard"},
                                         {"--gamma 0.1 --frequency 12 --medium wet", "--medium"},
                                         {"--gamma 0.1 --frequency 12 --jobs -1", "--jobs"}}) {
    const auto r = run_liquefy(base + " " + c.flags);
    EXPECT_EQ(r.code, 2) << c.flags << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.names)) << c.flags << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(d.path / "runs"));  // nothing written for bad flags
}

}  // namespace

// issue 12: a sweep under records, one grid point per record and scaling, named after the
// record; every run's index row says which record (file, hash, factor, Arias, D5-95), and a
// rerun finds them all done. The two scalings make two runs with two hashes and factors in the
// ratio of the targets (the same window of the same record).
TEST(SweepCli, RecordsAtTwoScalingsAreRunIndexedWithTheirRecordAndResume) {
  Dir d("records");
  const std::string args = "sweep " + d.small() +
                           " --motion models/motions/kt_f6_8s.AT2 --target-pga 0.05,0.1 "
                           "--set shaking.end=0.03 --jobs 1 --out '" +
                           d / "runs" + "'";
  auto r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = index_table(slurp(d / "runs/index.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("run"), "sat_kt_f6_8s_pga0.05");
  EXPECT_EQ(rows[1].at("run"), "sat_kt_f6_8s_pga0.1");
  for (const auto& row : rows) {
    EXPECT_EQ(row.count("!fields"), 0u) << row.at("run");
    EXPECT_EQ(row.at("motion_file"), "models/motions/kt_f6_8s.AT2");
    EXPECT_EQ(row.at("motion_fnv1a64").substr(0, 2), "0x");
    EXPECT_EQ(row.at("status"), "done");
    EXPECT_NEAR(std::stod(row.at("duration_s")), 0.03, 1e-12) << "the record's window is the default duration";
  }
  EXPECT_NE(rows[0].at("motion_fnv1a64"), rows[1].at("motion_fnv1a64"));
  EXPECT_NEAR(std::stod(rows[1].at("motion_factor")) / std::stod(rows[0].at("motion_factor")), 2.0, 1e-8);
  EXPECT_NEAR(std::stod(rows[1].at("motion_arias_m_s")) / std::stod(rows[0].at("motion_arias_m_s")), 4.0, 1e-6);
  EXPECT_TRUE(has(slurp(d / "runs/sat_kt_f6_8s_pga0.1.csv"), "# motion_file: models/motions/kt_f6_8s.AT2\n"));
  r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "2 already done, 0 to run")) << r.err;
  // The job-array script carries the records and their scaling.
  r = run_liquefy(args + " --sbatch 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "models/motions/kt_f6_8s.AT2'")) << r.out;
  EXPECT_TRUE(has(r.out, "--target-pga '0.05,0.1'")) << r.out;
}

TEST(SweepCli, RecordFlagsAndSineFlagsDoNotMix) {
  Dir d("recordflags");
  const std::string base = "sweep " + d.small() + " --out '" + d / "runs" + "'";
  const std::pair<std::string, std::string> cases[] = {
      {" --motion models/motions/kt_f6_8s.AT2 --gamma 0.1", "--gamma does not apply to --motion runs"},
      {" --motion models/motions/kt_f6_8s.AT2 --frequency 12", "--frequency does not apply to --motion runs"},
      {" --gamma 0.1 --scale 2", "--scale applies to --motion runs only"},
      {" --motion models/motions/kt_f6_8s.AT2 --target-pga 0.1 --scale 2",
       "--target-pga and --scale both scale the records"},
      {" --motion models/motions/kt_f6_8s.AT2 --target-pga 0", "--target-pga"},
  };
  for (const auto& [flags, message] : cases) {
    const auto r = run_liquefy(base + flags);
    EXPECT_EQ(r.code, 2) << flags;
    EXPECT_TRUE(has(r.err, message)) << flags << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(d / "runs/index.csv"));
}
