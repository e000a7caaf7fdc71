// Speed of the DEM's shaking stage as a user's run does it: `liquefy dem models/paper_dem.toml
// --gamma 0.1 --frequency 12` (2000 grains and the intruder, dt = 1e-6 s, the floor moving with
// the walls), through the same DemRun::advance that `liquefy dem` calls, rows recorded every
// output interval. One iteration = 1 ms of shaking (1000 steps). Reports particle-steps per
// second, TSC cycles per particle-step (the time-stamp counter ticks at the nominal clock, so
// this is wall time in cycles, not a hardware count), the same from the process's CPU time
// (what the run cost where the machine is shared: time the threads waited for a core is not
// in it, spinning at a barrier is), pairs and rebuilds.
// The packed bed and the settled run (intruder at rest) are cached in the build tree: making
// them once takes minutes.
//   build/liquefy_dem_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <gsl/gsl_errno.h>
#include <sys/resource.h>
#include <x86intrin.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "liquefy/core/units.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/scene_reader.hpp"

using namespace liquefy;

namespace {

struct Paper {
  dem::DemScene scene;
  dem::ShakeSpec shake;
  std::string settled;  // checkpoint of the run at rest, about to shake
};

const Paper& paper() {
  static const Paper p = [] {
    Paper q;
    q.scene = *io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml").dem;
    const double omega = 2.0 * pi * 12.0;
    q.shake = {0.1 * standard_gravity / (omega * omega), 12.0, 1e6};  // Gamma = 0.1 at 12 Hz, never ending
    const std::string dir = LIQUEFY_BINARY_DIR "/bed-cache";
    const std::string bed_path = io::bed_cache_path(dir, q.scene);
    q.settled = bed_path + ".settled-g0.1-f12.ckpt";
    try {
      if (std::filesystem::exists(q.settled)) io::load_checkpoint(q.settled, q.scene, q.shake, 1);
    } catch (const std::exception& e) {  // made by another version of the run: settle anew
      std::fprintf(stderr, "%s: %s\n", q.settled.c_str(), e.what());
      std::filesystem::remove(q.settled);
    }
    if (!std::filesystem::exists(q.settled)) {
      auto bed = io::load_cached_bed(bed_path);
      if (!bed) {
        std::fprintf(stderr, "packing the paper bed once (minutes); cached in %s\n", bed_path.c_str());
        bed = dem::pack_bed(q.scene, 2);
        io::save_cached_bed(bed_path, *bed);
      }
      std::fprintf(stderr, "settling the intruder once; cached in %s\n", q.settled.c_str());
      io::save_checkpoint(q.settled, dem::DemRun(q.scene, *bed, q.shake, 2));
    }
    return q;
  }();
  return p;
}

void BM_DemShaking(benchmark::State& state) {
  const Paper& p = paper();
  const int threads = static_cast<int>(state.range(0));
  auto run = io::load_checkpoint(p.settled, p.scene, p.shake, threads);
  if (!run) {
    state.SkipWithError("no settled run");
    return;
  }
  run->advance(0.001);  // warm the neighbour list and caches
  const long rebuilds0 = run->engine().rebuilds();
  const unsigned long long tsc0 = __rdtsc();
  const std::clock_t cpu0 = std::clock();  // the process's CPU time, all threads
  const auto wall0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (auto failure = run->advance(0.001)) state.SkipWithError(failure->str().c_str());
  }
  const unsigned long long tsc = __rdtsc() - tsc0;
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double psteps_per_iter = 1000.0 * static_cast<double>(run->engine().particles().size());
  const double psteps = psteps_per_iter * static_cast<double>(state.iterations());
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(psteps_per_iter, benchmark::Counter::kIsIterationInvariantRate);
  // Every thread's cycles: one core's cost of a particle-step.
  state.counters["tsc_cycles_per_particle_step"] = static_cast<double>(tsc) * threads / psteps;
  // CPU seconds over all threads, in TSC cycles (the TSC's rate measured over the loop).
  state.counters["cpu_cycles_per_particle_step"] = cpu_s * (static_cast<double>(tsc) / wall_s) / psteps;
  state.counters["particle_steps_per_cpu_s"] = psteps / cpu_s;  // one core's rate
  state.counters["pairs"] = static_cast<double>(run->engine().pair_count());
  // Of those, in contact after the last step: the pairs the contact law runs for.
  state.counters["touching_pairs"] = static_cast<double>(run->engine().touching_pair_count());
  // Neighbour-list rebuilds run on one thread: their share bounds the 2-thread speed-up.
  state.counters["rebuilds_per_1000_steps"] =
      static_cast<double>(run->engine().rebuilds() - rebuilds0) / static_cast<double>(state.iterations());
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["peak_rss_MiB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_DemShaking)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  gsl_set_error_handler_off();
  benchmark::Initialize(&argc, argv);
  paper();  // pack and settle (or load) before timing anything
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
