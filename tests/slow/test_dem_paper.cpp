// The physics the paper reports, on the paper's own DEM scene (models/paper_dem.toml:
// 2000 grains, 30 cm box, dt = 1e-6 s). Label `slow`: packing the bed takes minutes (it is
// cached in the build tree for reruns) and each run simulates 2 s of shaking.
//   ctest --test-dir build -L slow --output-on-failure
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "liquefy/analysis/regime.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/scene_reader.hpp"

using namespace liquefy;

namespace {

const dem::Bed& paper_bed(const dem::DemScene& scene, int threads) {
  static std::optional<dem::Bed> bed;
  if (!bed) {
    const std::string path = io::bed_cache_path(LIQUEFY_BINARY_DIR "/bed-cache", scene);
    bed = io::load_cached_bed(path);
    if (!bed) {
      bed = dem::pack_bed(scene, threads);
      io::save_cached_bed(path, *bed);
    }
  }
  return *bed;
}

struct Outcome {
  analysis::RunClass cls;
  dem::DemSummary summary;
};

Outcome shake(double gamma, bool saturated, double duration) {
  auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml");
  dem::DemScene scene = *loaded.dem;
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const dem::Bed& bed = paper_bed(scene, threads);  // the bed is packed dry: shared by both
  scene.saturated = saturated;
  const double f = 12.0, w = 2.0 * pi * f;
  dem::DemRun run(scene, bed, {gamma * standard_gravity / (w * w), f, duration}, threads);
  while (!run.done()) {
    const auto failure = run.advance(0.1);
    EXPECT_FALSE(failure) << failure->str();
    if (failure) break;
  }
  std::vector<double> chi, ay;
  for (const auto& r : run.rows()) {
    chi.push_back(r.chi);
    if (r.t >= scene.accel_window) ay.push_back(r.ay);
  }
  return {analysis::classify_run(chi, ay), run.summary()};
}

}  // namespace

TEST(PaperDem, PackingPorosityIsThePapers) {
  auto loaded = io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml");
  const auto& bed = paper_bed(*loaded.dem, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  // Paper: 0.196-0.199 for 2000 grains; the issue allows 0.18-0.21 for another random bed.
  EXPECT_GT(bed.porosity, 0.18);
  EXPECT_LT(bed.porosity, 0.21);
  EXPECT_EQ(bed.grains.size(), 2000u);
}

TEST(PaperDem, SaturatedAtGammaOneHundredthIsRigid) {
  const auto o = shake(0.01, true, 2.0);
  EXPECT_EQ(o.cls.regime, physics::Regime::rigid) << "chi drop " << o.cls.chi_drop;
}

TEST(PaperDem, SaturatedInTheHlBandSinksTowardIsostasy) {
  const auto o = shake(0.2, true, 2.0);  // Gamma_HL = 0.0286 < 0.2 < Gamma_GEL_im
  EXPECT_EQ(o.cls.regime, physics::Regime::hl) << "chi drop " << o.cls.chi_drop << ", accel s.d. " << o.cls.accel_sd;
  EXPECT_GT(o.summary.h_final, o.summary.h0);
  ASSERT_TRUE(o.summary.h_final_over_iso);
  EXPECT_LT(*o.summary.h_final_over_iso, 1.15);
}

TEST(PaperDem, DryAtTheSameGammaDoesNotSink) {
  const auto o = shake(0.2, false, 2.0);  // dry: rigid below mu = 0.6
  EXPECT_EQ(o.cls.regime, physics::Regime::rigid) << "chi drop " << o.cls.chi_drop;
}
