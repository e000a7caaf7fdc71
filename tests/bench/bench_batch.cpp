// sink --batch: the per-scene estimate (ns per scene, one thread) and the batch core, parse +
// estimate + format of a 64k-row chunk (scenes/s on 1 and 2 threads). The footing scene
// (a box: the analytic closed form), every row a different site; and a sphere scene whose
// every row is H.L. and overdamped within the default tolerance, through the closed-form
// travel time (path:0) or, as before it, an ODE per row (path:1, solver.integrator = cvode-bdf,
// which the ladder would pick for these rows otherwise).
#include <benchmark/benchmark.h>

#include <ctime>
#include <string>
#include <vector>

#include "liquefy/io/batch.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/estimate.hpp"

namespace {

const liquefy::io::LoadedScene& footing() {
  static const auto s = liquefy::io::load_scene(LIQUEFY_SOURCE_DIR "/models/footing_on_sand.toml");
  return s;
}

// H.L. to G.E.L. over 0.02 .. 0.08 m at 1.5 Hz (Gamma 0.18 .. 0.72), densities 250 .. 549.
std::string rows_text(int n) {
  std::string t = "shaking.amplitude_m,intruder.density_kg_m3,medium.friction\n";
  for (int i = 0; i < n; ++i)
    t += std::to_string(0.02 + 0.06 * (i % 1000) / 1000.0) + "," + std::to_string(250 + i % 300) + "," +
         std::to_string(0.55 + (i % 13) * 0.01) + "\n";
  return t;
}

// The timed loop of the estimate benchmarks: estimate_sink over 1024 scenes in turn, and the
// fraction of them answered without an ODE.
void time_estimates(benchmark::State& state, const std::vector<liquefy::physics::Scene>& scenes,
                    const liquefy::sinking::SinkOptions& solver) {
  std::size_t i = 0, analytic = 0;
  for (auto _ : state) {
    const auto e = liquefy::sinking::estimate_sink(scenes[i++ & 1023], solver);
    analytic += e.path != liquefy::sinking::EstimatePath::needs_integration;
    benchmark::DoNotOptimize(e.h_final);
  }
  state.counters["analytic_fraction"] = static_cast<double>(analytic) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

void BM_EstimateSink(benchmark::State& state) {
  const auto& base = footing();
  std::vector<liquefy::physics::Scene> scenes(1024, base.scene);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    scenes[i].shaking->amplitude = 0.02 + 0.06 * static_cast<double>(i) / 1024.0;
    scenes[i].intruder.density = 250.0 + static_cast<double>(i % 300);
  }
  time_estimates(state, scenes, base.solver);
}
BENCHMARK(BM_EstimateSink);

void BM_BatchChunk(benchmark::State& state) {
  const int rows = 65536;
  const std::string text = rows_text(rows);
  const auto header_end = text.find('\n');
  liquefy::io::BatchEngine engine(footing(), "bench.csv", std::string_view(text).substr(0, header_end), 1);
  std::vector<liquefy::io::BatchEngine::Row> rs;
  for (std::size_t b = header_end + 1, line = 2; b < text.size(); ++line) {
    const auto e = text.find('\n', b);
    rs.push_back({static_cast<long>(line), b, e - b});
    b = e + 1;
  }
  std::string out;
  timespec c0{}, c1{};  // the process's CPU time, as in BM_BatchChunkSphere
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  for (auto _ : state) {
    out.clear();
    engine.run_chunk(text, rs, static_cast<int>(state.range(0)), out);
    benchmark::DoNotOptimize(out.data());
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
  const double done = static_cast<double>(rows) * static_cast<double>(state.iterations());
  state.counters["scenes_per_s"] = benchmark::Counter(done, benchmark::Counter::kIsRate);
  state.counters["scenes_per_cpu_s"] = done / cpu;
  state.counters["integrated"] = static_cast<double>(engine.integrated) / static_cast<double>(engine.rows_done);
}
BENCHMARK(BM_BatchChunk)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

// The lab sphere with a drag constant 15x the paper's (C = 0.3 m): strongly damped, so the
// ladder takes the overdamped model at the default tolerance 2e-2 (inertial lag <= 6e-3).
liquefy::io::LoadedScene sphere_scene(bool ode) {
  auto s = liquefy::io::load_scene(LIQUEFY_SOURCE_DIR "/models/lab_experiment.toml");
  s.scene.drag.constant = 0.3;
  if (ode) s.solver.integrator = "cvode-bdf";
  return s;
}

// H.L. over 2.5 .. 6 mm at 1.6 Hz (Gamma 0.026 .. 0.062, Gamma_HL = 0.023), densities
// 900 .. 1029 kg/m^3 (rho_eff = 1032), immersed fractions 0.05 .. 0.35, shaking for 1 .. 20 s
// (tau is 5 .. 20 s, so no row settles: each inverts t(h) at the end of shaking).
double sphere_duration(int i) { return 1.0 + 19.0 * (i % 101) / 101.0; }
std::string sphere_rows_text(int n) {
  std::string t = "shaking.amplitude_m,intruder.density_kg_m3,intruder.immersed_fraction,shaking.duration_s\n";
  for (int i = 0; i < n; ++i)
    t += std::to_string(0.0025 + 0.0035 * (i % 1000) / 1000.0) + "," + std::to_string(900 + i % 130) + "," +
         std::to_string(0.05 + 0.3 * (i % 17) / 17.0) + "," + std::to_string(sphere_duration(i)) + "\n";
  return t;
}

// The estimate alone on the sphere rows' scenes (ns per scene, one thread): the closed-form
// travel time, its bracketed Newton inverse and the ladder's bounds, against the rest of a row.
void BM_EstimateSinkSphere(benchmark::State& state) {
  const auto base = sphere_scene(false);
  std::vector<liquefy::physics::Scene> scenes(1024, base.scene);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    auto& in = scenes[i].intruder;
    scenes[i].shaking->amplitude = 0.0025 + 0.0035 * static_cast<double>(i) / 1024.0;
    in.density = 900.0 + static_cast<double>(i % 130);
    in.initial_depth = liquefy::physics::depth_for_immersed_volume(
        in.shape, (0.05 + 0.3 * (i % 17) / 17.0) * liquefy::physics::volume(in.shape));
    scenes[i].shaking->duration = sphere_duration(static_cast<int>(i));
  }
  time_estimates(state, scenes, base.solver);
}
BENCHMARK(BM_EstimateSinkSphere);

// The same for the paper's DEM disc (the overdamped model at the default tolerance): its
// travel time is a Chebyshev series fitted once per scene (32 terms here), then inverted.
void BM_EstimateSinkDisc(benchmark::State& state) {
  const auto base = liquefy::io::load_scene(LIQUEFY_SOURCE_DIR "/models/paper_dem.toml");
  std::vector<liquefy::physics::Scene> scenes(1024, base.scene);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    auto& in = scenes[i].intruder;
    in.density = 900.0 + static_cast<double>(i % 100);
    in.initial_depth = liquefy::physics::depth_for_immersed_volume(
        in.shape, (0.2 + 0.3 * (i % 17) / 17.0) * liquefy::physics::volume(in.shape));
    scenes[i].shaking->duration = 0.5 + 5.0 * static_cast<double>(i % 101) / 101.0;
  }
  time_estimates(state, scenes, base.solver);
}
BENCHMARK(BM_EstimateSinkDisc);

// The isostatic depth alone (a Brent root on V_im): one per row for h_eq, one more for a row's
// initial depth from its immersed fraction.
void BM_SphereIsostaticDepth(benchmark::State& state) {
  const auto shape = liquefy::physics::Shape::sphere(0.02);
  double x = 0.0;
  int i = 0;
  for (auto _ : state) {
    x += liquefy::physics::depth_for_immersed_volume(
        shape, (0.1 + 0.8 * (i++ & 1023) / 1024.0) * liquefy::physics::volume(shape));
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SphereIsostaticDepth);

void BM_BatchChunkSphere(benchmark::State& state) {
  const int rows = 16384;
  const std::string text = sphere_rows_text(rows);
  const auto header_end = text.find('\n');
  const auto scene = sphere_scene(state.range(1) == 1);
  liquefy::io::BatchEngine engine(scene, "bench.csv", std::string_view(text).substr(0, header_end), 1);
  std::vector<liquefy::io::BatchEngine::Row> rs;
  for (std::size_t b = header_end + 1, line = 2; b < text.size(); ++line) {
    const auto e = text.find('\n', b);
    rs.push_back({static_cast<long>(line), b, e - b});
    b = e + 1;
  }
  std::string out;
  // The process's CPU time over all threads: on a loaded machine the wall rate is the share
  // of the cores this process got, while rows per CPU-second is the cost of a row.
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  for (auto _ : state) {
    out.clear();
    engine.run_chunk(text, rs, static_cast<int>(state.range(0)), out);
    benchmark::DoNotOptimize(out.data());
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
  const double done = static_cast<double>(rows) * static_cast<double>(state.iterations());
  state.counters["scenes_per_s"] = benchmark::Counter(done, benchmark::Counter::kIsRate);
  state.counters["scenes_per_cpu_s"] = done / cpu;
  state.counters["integrated"] = static_cast<double>(engine.integrated) / static_cast<double>(engine.rows_done);
  state.counters["hl"] = static_cast<double>(engine.regime_count[1]) / static_cast<double>(engine.rows_done);
}
BENCHMARK(BM_BatchChunkSphere)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "path"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
