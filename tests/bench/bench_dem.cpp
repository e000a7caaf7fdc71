// Speed of the DEM's shaking stage on the paper scene (models/paper_dem.toml: 2000 grains,
// dt = 1e-6 s), with 1 and 2 threads: particle-steps per second, and the peak memory.
// The packed bed is cached in the build tree (packing it once takes minutes).
//   build/liquefy_dem_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <gsl/gsl_errno.h>
#include <sys/resource.h>

#include <cstdio>

#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/scene_reader.hpp"

using namespace liquefy;

namespace {

struct Paper {
  dem::DemScene scene;
  dem::Bed bed;
};

const Paper& paper() {
  static const Paper p = [] {
    Paper q;
    q.scene = *io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml").dem;
    const std::string path = io::bed_cache_path(LIQUEFY_BINARY_DIR "/bed-cache", q.scene);
    auto bed = io::load_cached_bed(path);
    if (!bed) {
      std::fprintf(stderr, "packing the paper bed once (minutes); cached in %s\n", path.c_str());
      bed = dem::pack_bed(q.scene, 2);
      io::save_cached_bed(path, *bed);
    }
    q.bed = *bed;
    return q;
  }();
  return p;
}

// One iteration = 1000 steps of the shaking stage (1 ms at dt = 1e-6 s).
void BM_DemShaking(benchmark::State& state) {
  const Paper& p = paper();
  dem::EngineConfig cfg;
  cfg.law = p.scene.law();
  cfg.dt = p.scene.dt();
  cfg.thickness = p.scene.l();
  cfg.fluid_density = p.scene.fluid_density;
  cfg.box.width = p.scene.box_width;
  cfg.water_level = p.bed.water_level;
  cfg.threads = static_cast<int>(state.range(0));
  cfg.shaking = {0.0005, 2.0 * pi * 12.0, 0.0, true};  // Gamma = 0.29 at 12 Hz, the H.L. band
  dem::Engine engine(cfg, p.bed.grains);
  engine.advance(1000);  // warm the neighbour list and caches
  const long rebuilds0 = engine.rebuilds();
  for (auto _ : state) {
    auto failure = engine.advance(1000);
    if (failure) state.SkipWithError(failure->str().c_str());
  }
  const double psteps = 1000.0 * static_cast<double>(p.bed.grains.size());
  state.counters["particle_steps_per_s"] = benchmark::Counter(psteps, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pairs"] = static_cast<double>(engine.pair_count());
  // Neighbour-list rebuilds run on one thread: their share bounds the 2-thread speed-up.
  state.counters["rebuilds_per_1000_steps"] =
      static_cast<double>(engine.rebuilds() - rebuilds0) / static_cast<double>(state.iterations());
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["peak_rss_MiB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_DemShaking)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  gsl_set_error_handler_off();
  benchmark::Initialize(&argc, argv);
  paper();  // pack (or load) before timing anything
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
