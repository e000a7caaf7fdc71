// `liquefy analyze` and `liquefy phase` through the real binary, on a directory of synthetic
// DEM-like runs written here (headers as `liquefy dem` writes them; known regimes and
// half-lives), and on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "json.hpp"
#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("analyze_cli_" + name) {}
};

using liquefy::test::has;
using liquefy::test::json_number;

// The paper's DEM scale: h0 = 12 mm (half immersed), h_iso = 21.5 mm.
constexpr double h0 = 0.012, h_iso = 0.0215;

struct Run {
  std::string name;
  double gamma, pgv;
  bool saturated;
  double t_half;  // s; 0: does not sink
  double ay_sd;   // m/s^2
  int seed = 1;   // the realization (sweep --seeds)
};

// 10 s at 100 Hz: h = h_iso - (h_iso - h0) 2^(-t / t_half) plus 2e-5 m of noise, chi linear in h.
void write_run(const std::string& path, const Run& r, double h_rest = h0) {
  std::ofstream os(path);
  os << "# liquefy 0.1.0 dem trajectory of the intruder\n# scene: models/paper_dem.toml\n# seed: " << r.seed << "\n"
     << "# shaking: amplitude_m = 0.0005, frequency_Hz = 12, duration_s = 10, gamma = " << r.gamma
     << ", pgv_m_s = " << r.pgv << "\n"
     << "# bed: count = 2000, porosity = 0.197, water_level_m = 0.1, saturated = " << (r.saturated ? "true" : "false")
     << "\n"
     << "# intruder: radius_m = 0.012, density_kg_m3 = 1000, h0_m = " << h_rest << ", h_iso_m = " << h_iso << "\n"
     << "# dt_s = 1e-06, output_interval_s = 0.01, accel_window_s = 0.01\n"
     << "t_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m\n";
  os.precision(12);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2e-5), accel(0.0, r.ay_sd);
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.01;
    const double h =
        (r.t_half > 0 ? h_iso - (h_iso - h_rest) * std::exp2(-t / r.t_half) : h_rest + 1e-5 * t / 10) + noise(rng);
    os << t << ",0,0," << h << ',' << 1.0 - (h - h_rest) / (h_iso - h_rest) << ",0,0,0," << accel(rng) << ",0\n";
  }
}

// Six runs: three H.L. (one below Gamma_HL = 0.0286, which the analytic model calls rigid),
// one rigid, one G.E.L., one dry and rigid; and an index.csv the directory scan must skip.
void write_sweep(const Dir& d) {
  write_run(d / "hl1.csv", {"hl1", 0.2, 0.0265, true, 1.7, 0.2});
  write_run(d / "hl2.csv", {"hl2", 0.25, 0.053, true, 0.85, 0.2});
  write_run(d / "hl3.csv", {"hl3", 0.02, 0.002, true, 1.0, 0.2});
  write_run(d / "rigid.csv", {"rigid", 0.01, 0.0013, true, 0.0, 0.05});
  write_run(d / "gel.csv", {"gel", 0.5, 0.065, true, 0.5, 1.5});
  write_run(d / "dry.csv", {"dry", 0.3, 0.04, false, 0.0, 0.05});
  std::ofstream(d / "index.csv") << "file,gamma\nhl1.csv,0.2\n";
}

}  // namespace

TEST(AnalyzeCli, DirectoryGivesOneRowPerRunAndTheSummary) {
  Dir d("sweep");
  write_sweep(d);
  Dir o("out");
  const auto r = run_liquefy("analyze '" + d.path.string() + "' --out '" + o / "table.csv" + "' --master-curve '" +
                             o / "master.png" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"hl1.csv", "hl2.csv", "hl3.csv", "rigid.csv", "gel.csv", "dry.csv"})
    EXPECT_TRUE(has(r.out, f)) << f;
  EXPECT_FALSE(has(r.out, "index.csv"));
  EXPECT_TRUE(has(r.out, "runs         6: rigid 2, hl 3, gel 1 (dry 1)")) << r.out;
  EXPECT_TRUE(has(r.out, "over 3 H.L. run(s) with a half-life")) << r.out;
  EXPECT_FALSE(has(r.out, "nan"));
  const std::string csv = slurp(o / "table.csv");
  EXPECT_TRUE(
      has(csv, "\nfile,saturated,gamma,f_Hz,pgv_m_s,regime,chi_final,chi_drop,accel_sd_m_s2,t_half_s,t_half_pgv_m,"));
  EXPECT_TRUE(fs::file_size(o / "master.png") > 1000);
}

TEST(AnalyzeCli, JsonHalfLivesAndTheMedianOfTHalfTimesPgv) {
  Dir d("json");
  write_sweep(d);
  const auto r =
      run_liquefy("analyze '" + (d / "hl1.csv") + "' '" + (d / "hl2.csv") + "' '" + (d / "hl3.csv") + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has(r.out, "nan"));
  EXPECT_TRUE(has(r.out, "\"law\": \"exp\""));
  // hl1 and hl2 have t_half * PGV = 1.7 s x 0.0265 m/s = 0.85 s x 0.053 m/s = 0.04505 m, hl3
  // 0.002 m: the median is 0.04505 m. 3 %: the half-life test's tolerance for noise on h on
  // the grid point h_inf = h_iso (here 2e-5 m of noise: less than there).
  EXPECT_NEAR(json_number(r.out, "t_half_pgv_median_m"), 0.04505, 0.03 * 0.04505) << r.out;
  EXPECT_NEAR(json_number(r.out, "t_half_s"), 1.7, 0.03 * 1.7) << r.out;  // the first run's
  EXPECT_EQ(json_number(r.out, "hl"), 3);
  // These runs have no '# accel:' line (written as before the in-run statistic): the s.d. is
  // the CSV rows' estimate, and analyze says so.
  EXPECT_TRUE(has(r.out, "\"accel_sd_from\": \"csv_rows\"")) << r.out;
  EXPECT_FALSE(has(r.out, "\"accel_sd_from\": \"run\"")) << r.out;
  const auto text = run_liquefy("analyze '" + (d / "hl1.csv") + "'");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_TRUE(has(text.out, "1 of 1 run(s) have no '# accel:' header line")) << text.out;
}

TEST(AnalyzeCli, TheHeadersAccelSdDecidesTheRegimeOverTheRows) {
  // The same run with an '# accel:' line added: its value (here above 0.6 m/s^2) classifies
  // it, whatever the rows' ay say.
  Dir d("accel_header");
  write_sweep(d);
  std::ifstream in(d / "hl1.csv");
  std::string first;
  std::getline(in, first);  // the '# liquefy VERSION' line stays first
  std::stringstream rest;
  rest << in.rdbuf();
  std::ofstream(d / "hl1_accel.csv") << first << "\n# accel: sd_m_s2 = 0.75, sample_s = 0.0001, window_s = 0.01\n"
                                     << rest.str();
  const auto r = run_liquefy("analyze '" + (d / "hl1_accel.csv") + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"regime\": \"gel\"")) << r.out;
  EXPECT_TRUE(has(r.out, "\"accel_sd_from\": \"run\"")) << r.out;
  EXPECT_EQ(json_number(r.out, "accel_sd_m_s2"), 0.75);
}

TEST(PhaseCli, WritesThePlotAndReportsTheAgreementShare) {
  Dir d("phase");
  write_sweep(d);
  Dir o("phase_out");
  const auto r =
      run_liquefy("phase '" + d.path.string() + "' --plot '" + o / "phase.png" + "' --out '" + o / "phase.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  // paper_dem.toml: Gamma_HL = 0.6 x 50 / 1050 = 0.02857, Gamma_GEL_im = 0.3. hl3 sinks at
  // Gamma = 0.02 < Gamma_HL: the one mismatch; the dry run (Gamma 0.3 < mu) is rigid as predicted.
  EXPECT_TRUE(has(r.out, "Gamma_HL = 0.02857, Gamma_GEL_im = 0.3")) << r.out;
  EXPECT_TRUE(has(r.out, "agreement    5 of 6 runs (83.3 %)")) << r.out;
  EXPECT_TRUE(has(r.out, "hl3.csv: Gamma = 0.02, f = 12 Hz: measured hl, predicted rigid")) << r.out;
  EXPECT_TRUE(fs::file_size(o / "phase.png") > 1000);
  const std::string csv = slurp(o / "phase.csv");
  EXPECT_TRUE(has(csv, "hl3.csv,true,12,0.02,0.002,hl,rigid,false,")) << csv;
  EXPECT_TRUE(has(csv, "dry.csv,false,12,0.3,0.04,rigid,rigid,true,")) << csv;
}

TEST(PhaseCli, TheGelBoundaryComesFromEachRunsMeasuredH0) {
  // The DEM's intruder rests a third immersed, not half as paper_dem.toml's immersed_fraction
  // says: V_im(h0) / V = 0.33 at h0 = 8.7556 mm (a circular segment of the 12 mm disc), so
  // Gamma_GEL_im = mu (1 - 0.33 rho_w / rho_B) = 0.6 x 0.67 = 0.402, not 0.3. A run at
  // Gamma = 0.35 that sinks with a quiet intruder (H.L.) is then predicted H.L.: the scene's
  // h0 would call it G.E.L.
  Dir d("phase_h0");
  write_run(d / "third.csv", {"third", 0.35, 0.046, true, 1.0, 0.2}, 0.0087556);
  Dir o("phase_h0_out");
  const auto r = run_liquefy("phase '" + d.path.string() + "' --out '" + o / "phase.csv" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  // h0 is written with 6 digits (8.7556 mm): 1e-6 of it moves Gamma_GEL_im by ~1e-7.
  EXPECT_NEAR(json_number(r.out, "gamma_gel_immersed"), 0.402, 1e-6) << r.out;
  EXPECT_EQ(json_number(r.out, "share"), 1.0) << r.out;
  const std::string csv = slurp(o / "phase.csv");
  EXPECT_TRUE(has(csv, "third.csv,true,12,0.35,0.046,hl,hl,true,")) << csv;
  EXPECT_TRUE(has(csv, ",0.0087556,,,,\n"))
      << csv;  // the run's h0, beside the boundary it gives (a lone run: no shares)
  // Half immersed, the same run is past the boundary: G.E.L. predicted, a mismatch.
  write_run(d / "third.csv", {"third", 0.35, 0.046, true, 1.0, 0.2});
  const auto half = run_liquefy("phase '" + d.path.string() + "' --json");
  ASSERT_EQ(half.code, 0) << half.err;
  EXPECT_NEAR(json_number(half.out, "gamma_gel_immersed"), 0.3, 1e-6) << half.out;
  EXPECT_EQ(json_number(half.out, "share"), 0.0) << half.out;
}

TEST(PhaseCli, SceneFlagOverridesTheRunsScene) {
  Dir d("phase_scene");
  write_sweep(d);
  // lab_experiment.toml: mu = 0.48, rho_s = 1050: Gamma_HL = 0.02286, so hl3 at 0.02 stays a mismatch.
  const auto r = run_liquefy("phase '" + (d / "hl1.csv") + "' --scene models/lab_experiment.toml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "gamma_hl"), 0.48 * 50.0 / 1050.0, 1e-9) << r.out;
  EXPECT_EQ(json_number(r.out, "share"), 1.0);
}

TEST(AnalyzeCli, BadRunsExitTwoNamingEveryFileAndLine) {
  Dir d("bad");
  std::ofstream(d / "a_nochi.csv") << "# liquefy 0.1.0 x\nt_s,h_m\n0,0.01\n";
  std::ofstream(d / "b_nan.csv") << "t_s,h_m,chi\n0,0.01,1\n0.1,nan,1\n";
  std::ofstream(d / "c_back.csv") << "t_s,h_m,chi\n0,0.01,1\n0.1,0.01,1\n0.05,0.01,1\n";
  const auto r = run_liquefy("analyze '" + d.path.string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "a_nochi.csv:2: chi column is missing")) << r.err;
  EXPECT_TRUE(has(r.err, "b_nan.csv:3: h_m = nan is not finite")) << r.err;
  EXPECT_TRUE(has(r.err, "c_back.csv:4: t_s")) << r.err;
  const auto none = run_liquefy("analyze /nonexistent/runs");
  EXPECT_EQ(none.code, 2);
  EXPECT_TRUE(has(none.err, "/nonexistent/runs' does not exist")) << none.err;
  const auto phase = run_liquefy("phase '" + (d / "b_nan.csv") + "' --plot '" + (d / "p.png") + "'");
  EXPECT_EQ(phase.code, 2);
  EXPECT_TRUE(has(phase.err, "b_nan.csv:3")) << phase.err;
  EXPECT_FALSE(fs::exists(d / "p.png"));
}

TEST(AnalyzeCli, MissingMetadataNamesFileAndKey) {
  Dir d("meta");
  std::ofstream(d / "sink.csv") << "# liquefy 0.1.0 sink trajectory\n# scene: models/lab_experiment.toml\n"
                                   "t_s,h_m,v_m_s,chi\n0,0.0086,0,1\n0.5,0.02,0.01,0.6\n";
  const auto r = run_liquefy("analyze '" + (d / "sink.csv") + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "sink.csv: shaking.pgv_m_s is missing")) << r.err;
}

TEST(AnalyzeCli, RealDemRunGivesTheDemsOwnRegimeAndAccelerationSd) {
  // A tiny real run (120 grains, 0.05 s: a few seconds): the header keys analyze reads are the
  // ones `liquefy dem` writes, and the classification is the same one on the same samples.
  Dir d("dem");
  // A bed cache that outlives the test (keyed by the scene, so never stale): packing the bed
  // is most of the cost, ~15 s the first time.
  const std::string cache = (fs::temp_directory_path() / "liquefy_analyze_cli_bed_cache").string();
  const auto dem = run_liquefy(
      "dem models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress "
      "--duration 0.05 --gamma 0.2 --bed-cache '" +
      cache + "' --out '" + d / "run.csv" + "' --json");
  ASSERT_EQ(dem.code, 0) << dem.err;
  const auto r = run_liquefy("analyze '" + d.path.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto regime_of = [](const std::string& json) {
    const auto at = json.find("\"regime\": \"");
    return at == std::string::npos ? std::string() : json.substr(at + 11, json.find('"', at + 11) - at - 11);
  };
  EXPECT_EQ(regime_of(r.out), regime_of(dem.out)) << r.out;
  EXPECT_NEAR(json_number(r.out, "accel_sd_m_s2"), json_number(dem.out, "accel_sd"),
              1e-6 * (1 + json_number(dem.out, "accel_sd")));
  EXPECT_NEAR(json_number(r.out, "gamma"), 0.2, 1e-6);
  // 0.05 s is far below the 3 s window: a status, never a number.
  EXPECT_TRUE(has(r.out, "\"t_half_s\": null")) << r.out;
  EXPECT_FALSE(has(r.out, "nan"));
  // And 0.6 of a 12 Hz period: no regime at all (issue 13 item 8), in both outputs alike.
  EXPECT_EQ(regime_of(dem.out), "too_short") << dem.out;
}

TEST(AnalyzeCli, ARunMadeWithOverridesIsReadFromAnywhereWithItsOwnScene) {
  // Issue 13 "Provenance": a run made with --set carries its effective scene, so phase and
  // analyze need no scene file: moved to another directory and read from a third, where the
  // header's `scene: models/paper_dem.toml` does not exist, it still gives its boundaries from
  // the scene it was made with (120 grains, a 5 cm box). An edited block is refused at its line.
  Dir d("provenance");
  fs::create_directories(d.path / "made");
  const std::string cache = (fs::temp_directory_path() / "liquefy_analyze_cli_bed_cache").string();
  const auto dem = run_liquefy(
      "dem models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress "
      "--duration 0.1 --gamma 0.2 --bed-cache '" +
      cache + "' --out '" + d / "made/run.csv" + "'");
  ASSERT_EQ(dem.code, 0) << dem.err;
  fs::create_directories(d.path / "moved");
  fs::create_directories(d.path / "elsewhere");
  fs::rename(d.path / "made/run.csv", d.path / "moved/run.csv");
  const std::string text = slurp(d / "moved/run.csv");
  EXPECT_TRUE(has(text, "# | count = 120\n")) << text.substr(0, 3000);
  EXPECT_TRUE(has(text, "# | box_width = 0.05")) << text.substr(0, 3000);
  const std::string elsewhere = (d.path / "elsewhere").string();
  const auto phase = run_liquefy("phase ../moved --json", elsewhere);
  ASSERT_EQ(phase.code, 0) << phase.err;
  EXPECT_TRUE(has(phase.out, "run.csv (effective scene)")) << phase.out;
  const auto analyze = run_liquefy("analyze ../moved", elsewhere);
  ASSERT_EQ(analyze.code, 0) << analyze.err;
  // One period and a fifth: a run with a regime.
  EXPECT_FALSE(has(analyze.out, "too_short")) << analyze.out;
  std::string edited = text;
  edited.replace(edited.find("# | count = 120\n"), 16, "# | count = 121\n");
  std::ofstream(d / "moved/run.csv") << edited;
  const auto refused = run_liquefy("analyze ../moved", elsewhere);
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_TRUE(has(refused.err, "moved/run.csv:")) << refused.err;
  EXPECT_TRUE(has(refused.err, "effective_scene.fnv1a64")) << refused.err;
  EXPECT_TRUE(has(refused.err, "edited after the run")) << refused.err;
}

namespace {

// Three seeds of one grid point (t_half 1.0, 1.2, 1.4 s at PGV 0.02 m/s: t_half * PGV 0.020,
// 0.024, 0.028 m) and a run of another point alone: the point's median and interval in the
// CSV and the text, nothing for the lone run.
// In d/runs: three seeds of one grid point (t_half 1.0, 1.2, 1.4 s at PGV 0.02 m/s) and, as
// lone.csv, a run of another point (another amplitude) alone.
void write_three_seeds_and_a_lone_run(const Dir& d) {
  fs::create_directories(d.path / "runs");
  for (int k = 0; k < 3; ++k)
    write_run(d / ("runs/sat_g0.2_f12_s" + std::to_string(k + 1) + ".csv"),
              {"", 0.2, 0.02, true, 1.0 + 0.2 * k, 0.05, k + 1});
  write_run(d / "runs/lone.csv", {"", 0.1, 0.01, true, 2.0, 0.05, 2});
  auto text = slurp(d / "runs/lone.csv");
  text.replace(text.find("amplitude_m = 0.0005"), 20, "amplitude_m = 0.0002");
  std::ofstream(d / "runs/lone.csv") << text;
}

TEST(AnalyzeCli, SeedsOfOneGridPointGetTheirMedianIntervalAndRegimeShares) {
  Dir d("ensemble");
  write_three_seeds_and_a_lone_run(d);
  const auto r = run_liquefy("analyze '" + d / "runs" + "' --out '" + d / "table.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "ensemble     sat Gamma 0.2 f 12 Hz, 3 seeds")) << r.out;
  EXPECT_TRUE(has(r.out, "rigid 0 %, hl 100 %, gel 0 %")) << r.out;
  // Three seeds: the median's interval is their range, a 75 % interval at best (1 - 2 / 2^3).
  EXPECT_TRUE(has(r.out, "with n = 3 seeds a median's 95 % CI lies within the seeds' range")) << r.out;
  EXPECT_TRUE(has(r.out, "at most 1 - 2^(1-n) = 75 %")) << r.out;
  EXPECT_EQ(r.out.find("ensemble ", r.out.find("ensemble ") + 1), std::string::npos) << "the lone run is no ensemble\n"
                                                                                     << r.out;
  std::istringstream in(slurp(d / "table.csv"));
  std::vector<std::string> columns;
  std::map<std::string, std::map<std::string, std::string>> rows;  // file stem -> column -> value
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (line.back() == ',') f.emplace_back();
    if (columns.empty()) {
      columns = f;
      continue;
    }
    ASSERT_EQ(f.size(), columns.size()) << line;
    auto& row = rows[fs::path(f[0]).stem().string()];
    for (std::size_t i = 0; i < f.size(); ++i) row[columns[i]] = f[i];
  }
  ASSERT_EQ(rows.size(), 4u);
  for (int k = 1; k <= 3; ++k) {
    const auto& row = rows.at("sat_g0.2_f12_s" + std::to_string(k));
    EXPECT_EQ(row.at("seed"), std::to_string(k));
    EXPECT_EQ(row.at("ensemble_seeds"), "3");
    EXPECT_NEAR(std::stod(row.at("t_half_pgv_median_m")), 0.024, 0.0012);
    // The interval of three values lies within them and holds the median.
    EXPECT_GE(std::stod(row.at("t_half_pgv_ci_lo_m")), 0.019);
    EXPECT_LE(std::stod(row.at("t_half_pgv_ci_hi_m")), 0.029);
    EXPECT_LE(std::stod(row.at("t_half_pgv_ci_lo_m")), std::stod(row.at("t_half_pgv_median_m")));
    EXPECT_GE(std::stod(row.at("t_half_pgv_ci_hi_m")), std::stod(row.at("t_half_pgv_median_m")));
    EXPECT_GT(std::stod(row.at("t_50_median_s")), 0.8);  // t_50 just under t_half: h_inf is h_iso
    EXPECT_LT(std::stod(row.at("t_50_median_s")), 1.3);
    EXPECT_GT(std::stod(row.at("h_final_over_iso_median")), 0.95);
    EXPECT_EQ(row.at("share_hl"), "1");
  }
  EXPECT_EQ(rows.at("lone").at("ensemble_seeds"), "");
  EXPECT_EQ(rows.at("lone").at("t_half_pgv_median_m"), "");
}

// A run copied into a second directory is one realization, not two: analysed together, the
// copy is named in a note and left out of the point's figures (it would narrow the interval).
TEST(AnalyzeCli, ADuplicateSeedIsCountedOnceAndNamed) {
  Dir d("ensemble_dup");
  fs::create_directories(d.path / "a");
  fs::create_directories(d.path / "b");
  for (int k = 0; k < 2; ++k)
    write_run(d / ("a/sat_g0.2_f12_s" + std::to_string(k + 1) + ".csv"),
              {"", 0.2, 0.02, true, 1.0 + 0.4 * k, 0.05, k + 1});
  fs::copy_file(d / "a/sat_g0.2_f12_s2.csv", d / "b/sat_g0.2_f12_s2.csv");
  const auto both = run_liquefy("analyze '" + d / "a" + "' '" + d / "b" + "'");
  ASSERT_EQ(both.code, 0) << both.err;
  EXPECT_TRUE(has(both.out, "ensemble     sat Gamma 0.2 f 12 Hz, 2 seeds")) << both.out;
  EXPECT_TRUE(has(both.out, "note         duplicate seed, counted once: " + d / "b/sat_g0.2_f12_s2.csv" +
                                " (seed 2, as " + d / "a/sat_g0.2_f12_s2.csv" + ")"))
      << both.out;
  // The point's median over the two distinct seeds: (0.020 + 0.028) / 2, not the 0.028 a
  // doubled second seed would give.
  const auto at = both.out.find("t_half*PGV ", both.out.find("ensemble     "));
  ASSERT_NE(at, std::string::npos) << both.out;
  EXPECT_NEAR(std::stod(both.out.substr(at + 11)), 0.024, 0.0012) << both.out;
}

}  // namespace

namespace {

// phase over seeds: a grid point's runs give the share of seeds in each regime (text, JSON and
// the CSV's share columns); a lone run leaves them empty.
TEST(PhaseCli, SeedsOfOneGridPointGiveTheShareOfEachRegime) {
  Dir d("phase_seeds");
  write_three_seeds_and_a_lone_run(d);
  const auto r = run_liquefy("phase '" + d / "runs" + "' --out '" + d / "phase.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "seeds        sat Gamma 0.2 f 12 Hz, 3 seeds: rigid 0/3, hl 3/3, gel 0/3; predicted hl"))
      << r.out;
  EXPECT_EQ(r.out.find("seeds        sat Gamma 0.1"), std::string::npos) << "the lone run has no shares\n" << r.out;
  const std::string csv = slurp(d / "phase.csv");
  EXPECT_TRUE(has(csv, ",h0_m,point_seeds,share_rigid,share_hl,share_gel\n")) << csv;
  std::size_t with_shares = 0, without = 0;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("file,", 0) == 0) continue;
    if (line.size() > 4 && line.substr(line.size() - 8) == ",3,0,1,0")
      ++with_shares;
    else if (line.substr(line.size() - 4) == ",,,,")
      ++without;
  }
  EXPECT_EQ(with_shares, 3u) << csv;
  EXPECT_EQ(without, 1u) << csv;
  const auto j = run_liquefy("phase '" + d / "runs" + "' --json");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(has(j.out, "\"seed_shares\": [\"sat Gamma 0.2 f 12 Hz, 3 seeds: rigid 0/3, hl 3/3")) << j.out;
  // The chart says it too, beside the point's stacked markers; the lone run gets no label.
  const auto c = liquefy::test::run_prefixed("LIQUEFY_PLOT_SCRIPT=1",
                                             "phase '" + d / "runs" + "' --plot '" + d / "phase.png" + "'");
  ASSERT_EQ(c.code, 0) << c.err;
  const std::string script = slurp(d / "phase.png" + ".gp");
  EXPECT_TRUE(has(script, "\"3 seeds: 3 H.L.\"")) << script;
  EXPECT_EQ(script.find("1 seeds"), std::string::npos) << script;
}

}  // namespace

// t_50 against PGV over the H.L. runs: three grid points of two seeds each with t_half =
// 0.02 m / PGV (1, 0.5, 0.25 s; the seeds 5 % either side), sinking for 10 s, so t_50 is
// t_half to 0.2 % (1 - 2^-(10 / t_half) of the settlement is done by the end): the exponent is
// -1, the interval holds it. A G.E.L. run and a rigid one at other PGVs are not H.L. runs and
// would move it if counted; two grid points alone give no line.
TEST(AnalyzeCli, TheExponentOfT50AgainstPgvOverTheHlSeeds) {
  Dir d("t50_pgv");
  fs::create_directories(d.path / "runs");
  const double pgvs[] = {0.02, 0.04, 0.08};
  for (int p = 0; p < 3; ++p)
    for (int k = 0; k < 2; ++k) {
      const std::string file = d / ("runs/sat_p" + std::to_string(p) + "_s" + std::to_string(k + 1) + ".csv");
      write_run(file, {"", 0.1 * (p + 1), pgvs[p], true, 0.02 / pgvs[p] * (k ? 1.05 : 0.95), 0.2, k + 1});
      // Each point its own amplitude, so the points are not seeds of one another.
      auto text = slurp(file);
      text.replace(text.find("amplitude_m = 0.0005"), 20, "amplitude_m = 0.000" + std::to_string(p + 1));
      std::ofstream(file) << text;
    }
  write_run(d / "runs/gel.csv", {"", 0.5, 0.16, true, 3.0, 1.5});
  write_run(d / "runs/rigid.csv", {"", 0.01, 0.01, true, 0.0, 0.05});
  const auto r = run_liquefy("analyze '" + d / "runs" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_number(r.out, "t_50_pgv_points"), 3) << r.out;
  EXPECT_EQ(json_number(r.out, "t_50_pgv_runs"), 6) << r.out;
  EXPECT_NEAR(json_number(r.out, "t_50_pgv_exponent"), -1.0, 0.01) << r.out;
  EXPECT_LE(json_number(r.out, "t_50_pgv_exponent_ci_lo"), -1.0) << r.out;
  EXPECT_GE(json_number(r.out, "t_50_pgv_exponent_ci_hi"), -1.0) << r.out;
  EXPECT_GT(json_number(r.out, "t_50_pgv_exponent_ci_hi"), json_number(r.out, "t_50_pgv_exponent_ci_lo"));
  const auto text = run_liquefy("analyze '" + d / "runs" + "'");
  EXPECT_TRUE(has(text.out, "t_50 ~ PGV^b over 6 H.L. run(s) at 3 grid points: b = -1")) << text.out;

  fs::remove(d / "runs/sat_p2_s1.csv"), fs::remove(d / "runs/sat_p2_s2.csv");
  const auto two = run_liquefy("analyze '" + d / "runs" + "' --json");
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_TRUE(has(two.out, "\"t_50_pgv_exponent\": null")) << two.out;
}
