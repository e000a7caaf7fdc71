// Cost of `liquefy fit` on the ensemble reference's H.L. runs (fits/paper_dem/hl, 27 runs), the
// README's command: overdamped model, a final-depth factor per run (range 0.3-1.5), with the
// leave-one-out refits and the model comparison (each model by Levenberg–Marquardt and by
// NLopt's BOBYQA), and the parts alone. CPU time is the measure (the machine may be shared);
// one iteration per repetition: ask for repetitions and read the median.
//
//   build/liquefy_bench --benchmark_filter=Fit --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/io/trajectory_reader.hpp"

namespace lf = liquefy::fit;
namespace fs = std::filesystem;

namespace {

// The H.L. runs of the reference sweep as `fit` builds them (scene: the runs' own, or the file
// they name, relative to the source tree, where the sweep was made).
const std::vector<lf::ReferenceRun>& reference_runs() {
  static const std::vector<lf::ReferenceRun> runs = [] {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(LIQUEFY_SOURCE_DIR "/fits/paper_dem/hl"))
      if (e.path().extension() == ".csv" && e.path().filename() != "index.csv") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    std::vector<lf::ReferenceRun> out;
    for (const auto& f : files) {
      auto t = liquefy::io::read_trajectory_csv(f);
      if (!liquefy::analysis::classify_trajectory(t).is(liquefy::physics::Regime::hl)) continue;
      if (!liquefy::analysis::run_conditions(t).saturated) continue;
      auto own = liquefy::io::run_scene_of(t.header);
      const auto scene =
          own ? own->scene : liquefy::io::load_scene(std::string(LIQUEFY_SOURCE_DIR) + "/" + t.meta.at("scene")).scene;
      out.push_back(lf::make_reference_run(scene, std::move(t)));
    }
    return out;
  }();
  return runs;
}

lf::FitOptions reference_options(lf::FitMethod method) {
  lf::FitOptions o;
  o.model = liquefy::sinking::Model::overdamped;
  o.depth_factor_per_run = true;
  o.final_depth_factor = {1.0, 0.3, 1.5};
  o.method = method;
  return o;
}

// The whole README command: fit, leave-one-out, comparison.
void BM_FitReferenceCommand(benchmark::State& state) {
  const auto& runs = reference_runs();
  const auto o = reference_options(lf::FitMethod::lm);
  for (auto _ : state) {
    const auto r = lf::fit_drag(runs, o);
    const auto scores = lf::compare_models(runs, o);
    benchmark::DoNotOptimize(r.drag.constant);
    benchmark::DoNotOptimize(scores.size());
    state.counters["C_m"] = r.drag.constant;
    state.counters["solves"] = static_cast<double>(r.solves);
  }
  state.counters["runs"] = static_cast<double>(runs.size());
}
BENCHMARK(BM_FitReferenceCommand)->Unit(benchmark::kSecond)->Iterations(1);

// One fit without leave-one-out or comparison, by each optimizer: 0 = lm, 1 = nlopt (BOBYQA).
void BM_FitReferenceOnce(benchmark::State& state) {
  const auto& runs = reference_runs();
  auto o = reference_options(state.range(0) == 0 ? lf::FitMethod::lm : lf::FitMethod::nlopt);
  o.leave_one_out = false;
  for (auto _ : state) {
    const auto r = lf::fit_drag(runs, o);
    benchmark::DoNotOptimize(r.drag.constant);
    state.counters["C_m"] = r.drag.constant;
    state.counters["evaluations"] = r.optimizer.evaluations;
    state.counters["solves"] = static_cast<double>(r.solves);
  }
}
BENCHMARK(BM_FitReferenceOnce)->Arg(0)->Arg(1)->ArgName("nlopt")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
