// Kill tests: `liquefy dem --checkpoint` and `liquefy sweep` killed with SIGKILL at
// pseudo-random moments (a fixed seed), spread from right after start to the end of an
// uninterrupted run. After every kill each file left must be complete (a trajectory CSV parses
// with the project's reader and ends with a whole line; a checkpoint loads; the sweep index
// parses and lists only finished runs); resuming must give the uninterrupted run's results
// bit for bit (one thread, as the DEM promises) and rerun no finished run. The default suite
// kills a handful of times, the `slow` label a few dozen. SI units throughout.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "json.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/io/sweep.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "run_binary.hpp"

namespace liquefy::test::kill {

namespace fs = std::filesystem;

// 120 grains in a 5 cm box: packs in about a second; a run of 0.15 s of shaking takes about
// a second of wall time on one thread.
inline const std::vector<std::string> small_overrides = {"dem.count=120", "dem.box_width=0.05"};
inline const std::string small_scene =
    "models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress";

// A bed cache that outlives the tests (keyed by the scene, so never stale): packing the bed
// takes longer than the runs.
inline std::string bed_cache() { return (fs::temp_directory_path() / "liquefy_kill_tests_bed_cache").string(); }

inline double wall_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Files under `dir` whose name marks a write in progress (`name.tmp.PID`), but those of a
// sweep index: the sweep leaves them (another host's shard may be writing its own).
inline std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.find(".tmp.") != std::string::npos && f.rfind("index.csv.tmp.", 0) != 0) out.push_back(e.path().string());
  }
  return out;
}

// A complete trajectory CSV: parses with the reader and its last line is whole.
inline void expect_complete_csv(const std::string& path) {
  const std::string text = slurp(path);
  ASSERT_FALSE(text.empty()) << path << " is empty";
  EXPECT_EQ(text.back(), '\n') << path << " ends mid-line";
  EXPECT_NO_THROW(io::read_trajectory_csv(path)) << path << " does not parse";
}

// The text without its `# index: ` line (which carries the run's wall time).
inline std::string without_index_line(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("# index: ", 0) != 0) out += line + "\n";
  return out;
}

// Kill moments over [0.02, 1.05] of what the attempt has to do (a whole run, or what a resumed
// one has left), so some land in start-up (bed cache, checkpoint load), most mid-run, some in
// the final writes or after the end. Stratified: the k-th of n moments falls at random in the
// k-th n-th of that span, so even a handful covers it from start to end.
struct Moments {
  explicit Moments(int count) : n(count) {}
  int n, k = 0;
  std::mt19937 rng{20240611u};
  std::uniform_real_distribution<double> u{0.0, 1.0};
  double next(double wall) { return (0.02 + 1.03 * ((k++ % n) + u(rng)) / n) * wall; }
};

// `liquefy dem --checkpoint` killed `kills` times. Each kill either leaves a checkpoint that
// the next attempt resumes from, or (a kill that came after the end) a finished run; then
// the outputs are removed and the next attempt starts afresh.
inline void dem_killed_at_random_moments(const std::string& name, int kills) {
  TempDir d("kill_dem_" + name);
  const double duration = 0.2;
  const std::string common = "dem " + small_scene + " --threads 1 --duration " + std::to_string(duration) +
                             " --bed-cache '" + bed_cache() + "'";
  ASSERT_EQ(run_liquefy("dem " + small_scene + " --duration 0.001 --bed-cache '" + bed_cache() + "'").code, 0);
  RunResult ref;
  const double wall = wall_of([&] { ref = run_liquefy(common + " --out '" + d / "ref.csv" + "' --json"); });
  ASSERT_EQ(ref.code, 0) << ref.err;
  // Most of a fresh run is settling the intruder; a resumed one has only the shaking left.
  const double shake_wall = json_number(ref.out, "shake_wall_s");
  ASSERT_GT(shake_wall, 0.0) << ref.out;
  const std::string reference = slurp(d / "ref.csv");

  // The checkpoint is loaded as `dem` loads it: same scene, shaking and thread count.
  const auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", small_overrides);
  const dem::ShakeSpec shake{loaded.scene.shaking->amplitude, loaded.scene.shaking->frequency, duration};

  const fs::path runs = d.path / "runs";
  fs::create_directories(runs);
  const std::string out = (runs / "run.csv").string(), ckpt = (runs / "x.ckpt").string();
  const std::string resumable = common + " --checkpoint '" + ckpt + "' --checkpoint-every 0 --out '" + out + "'";
  // A third of the kills counted from the start (most of a fresh run is settling the
  // intruder, before the first checkpoint); the others from when the checkpoint exists
  // (at once for a resumed run), over the shaking's wall time: mid-run and its last writes.
  const int from_start = (kills + 2) / 3;
  Moments start_moments(from_start), shake_moments(std::max(1, kills - from_start));
  int killed = 0, finished = 0, with_checkpoint = 0;
  for (int attempt = 0; killed < kills && attempt < 4 * kills; ++attempt) {
    const bool early = attempt % 3 == 0;
    const auto r = run_killed_when(resumable, early ? "true" : "[ -e '" + ckpt + "' ]",
                                   early ? start_moments.next(wall) : shake_moments.next(shake_wall));
    if (r.code == 0) {  // finished before the kill: the uninterrupted result, bit for bit
      ++finished;
      EXPECT_EQ(slurp(out), reference) << "attempt " << attempt;
      EXPECT_FALSE(fs::exists(ckpt));
      EXPECT_TRUE(temporaries(runs).empty()) << temporaries(runs).front();
      fs::remove_all(runs);
      fs::create_directories(runs);
      continue;
    }
    ASSERT_EQ(r.code, 137) << "attempt " << attempt << ": " << r.err;
    ++killed;
    with_checkpoint += fs::exists(ckpt);
    // Every file left is complete: the trajectory only ever appears whole, the checkpoint loads.
    if (fs::exists(out)) {
      expect_complete_csv(out);
      EXPECT_EQ(slurp(out), reference) << "attempt " << attempt;
    }
    if (fs::exists(ckpt)) {
      EXPECT_NO_THROW(EXPECT_TRUE(io::load_checkpoint(ckpt, *loaded.dem, shake, 1))) << attempt;
    }
  }
  EXPECT_EQ(killed, kills);
  // The last attempt's state, resumed to the end: nothing lost, nothing left behind.
  const auto r = run_liquefy(resumable);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(out), reference);
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_TRUE(temporaries(runs).empty());
  // Most kills really interrupted the shaking, leaving a checkpoint to resume from.
  EXPECT_GE(with_checkpoint, kills / 2) << "the kills all landed before the first checkpoint";
  ::testing::Test::RecordProperty("finished_between_kills", finished);
  ::testing::Test::RecordProperty("kills_with_a_checkpoint", with_checkpoint);
}

// What a finished run in a sweep directory is: its file's content and modification time.
struct Finished {
  std::string text;
  fs::file_time_type mtime;
};
inline std::map<std::string, Finished> finished_runs(const fs::path& dir) {
  std::map<std::string, Finished> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".csv" && e.path().filename() != "index.csv")
      out[e.path().filename().string()] = {slurp(e.path().string()), fs::last_write_time(e.path())};
  return out;
}

// index.csv parses: '#' header, the column line, one row of all the columns per finished run,
// each row exactly that run's own `# index:` row.
inline void expect_complete_index(const fs::path& dir) {
  const std::string text = slurp((dir / "index.csv").string());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "index.csv ends mid-line";
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
  }
  EXPECT_EQ(line, io::index_columns);
  const auto columns = std::count(line.begin(), line.end(), ',');
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << line;
    const std::string file = line.substr(0, line.find(',')) + ".csv";
    ASSERT_TRUE(fs::exists(dir / file)) << "index lists " << file << ", which is not there";
    EXPECT_EQ(io::read_run_file_info((dir / file).string()).index_row.value_or(""), line);
  }
}

// `liquefy sweep` (2 runs, one after the other) killed `kills` times; after each kill the
// same command resumes it.
inline void sweep_killed_at_random_moments(const std::string& name, int kills) {
  TempDir d("kill_sweep_" + name);
  const std::vector<double> gammas = {0.05, 0.2}, freqs = {12};
  const double duration = 0.05;
  const std::string base = "sweep " + small_scene + " --bed-cache '" + bed_cache() +
                           "' --gamma 0.05,0.2 --frequency 12 --duration 0.05 --jobs 1 --checkpoint-every 0.05";
  ASSERT_EQ(run_liquefy("dem " + small_scene + " --duration 0.001 --bed-cache '" + bed_cache() + "'").code, 0);
  RunResult ref;
  const double wall = wall_of([&] { ref = run_liquefy(base + " --out '" + d / "ref" + "'"); });
  ASSERT_EQ(ref.code, 0) << ref.err;
  const auto reference = finished_runs(d.path / "ref");
  const std::size_t total = reference.size();
  ASSERT_EQ(total, 2u);

  const auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml", small_overrides);
  const auto plan = io::plan_sweep(gammas, true, freqs, {true}, duration);
  const fs::path runs = d.path / "runs";
  const std::string args = base + " --out '" + runs.string() + "'";
  Moments moments(kills);
  int killed = 0;
  for (int attempt = 0; killed < kills && attempt < 4 * kills; ++attempt) {
    const auto before = fs::exists(runs) ? finished_runs(runs) : std::map<std::string, Finished>{};
    const double left = 1.0 - static_cast<double>(before.size()) / static_cast<double>(total);
    const auto r = run_killed_when(args, "true", moments.next(std::max(0.1, left) * wall));
    ASSERT_TRUE(r.code == 0 || r.code == 137) << "attempt " << attempt << ": " << r.err;
    if (fs::exists(runs)) {
      // Nothing finished was lost or rerun.
      const auto after = finished_runs(runs);
      for (const auto& [file, f] : before) {
        ASSERT_TRUE(after.count(file)) << file << " was lost";
        EXPECT_EQ(after.at(file).text, f.text) << file << " was rerun";
        EXPECT_TRUE(after.at(file).mtime == f.mtime) << file << " was rewritten";
      }
      // Every run file is complete and the uninterrupted run's, bar its wall time.
      for (const auto& [file, f] : after) {
        expect_complete_csv((runs / file).string());
        ASSERT_TRUE(reference.count(file)) << file;
        EXPECT_EQ(without_index_line(f.text), without_index_line(reference.at(file).text)) << file;
      }
      if (fs::exists(runs / "index.csv")) expect_complete_index(runs);
      // Every checkpoint loads for its run.
      for (const auto& p : plan) {
        const std::string ckpt = (runs / "checkpoints" / (p.name + ".ckpt")).string();
        if (!fs::exists(ckpt)) continue;
        dem::DemScene scene = *loaded.dem;
        scene.saturated = p.saturated;
        EXPECT_NO_THROW(EXPECT_TRUE(io::load_checkpoint(ckpt, scene, p.shake, 1))) << ckpt;
      }
    }
    if (r.code == 0) {  // finished: the whole sweep, nothing left behind; then afresh
      EXPECT_EQ(finished_runs(runs).size(), total);
      EXPECT_TRUE(fs::is_empty(runs / "checkpoints"));
      EXPECT_TRUE(temporaries(runs).empty()) << temporaries(runs).front();
      fs::remove_all(runs);
      continue;
    }
    ++killed;
  }
  EXPECT_EQ(killed, kills);
  const auto before = finished_runs(runs);
  const auto r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, std::to_string(before.size()) + " already done")) << r.err;
  const auto after = finished_runs(runs);
  ASSERT_EQ(after.size(), total);
  for (const auto& [file, f] : before) EXPECT_EQ(after.at(file).text, f.text) << file << " was rerun";
  for (const auto& [file, f] : after)
    EXPECT_EQ(without_index_line(f.text), without_index_line(reference.at(file).text)) << file;
  expect_complete_index(runs);
  EXPECT_TRUE(fs::is_empty(runs / "checkpoints"));
  EXPECT_TRUE(temporaries(runs).empty()) << temporaries(runs).front();
}

}  // namespace liquefy::test::kill
