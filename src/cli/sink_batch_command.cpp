// `liquefy sink SCENE --batch sites.csv --out results.csv`: the scene evaluated once per row
// of a CSV of sites (io/batch.hpp), with a progress bar on a terminal.
#include <algorithm>
#include <iostream>
#include <ostream>
#include <thread>

#include "commands.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/batch.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/motion/record_law.hpp"
#include "progress.hpp"

namespace liquefy::cli {

int run_sink_batch(const SinkCommandOptions& opts, std::ostream& out) {
  std::vector<ConfigProblem> problems;
  if (opts.out_csv.empty())
    problems.push_back({"", "--out", "is missing: --batch writes its results to --out FILE.csv"});
  if (!opts.plot_png.empty())
    problems.push_back({"", "--plot", "does not apply to --batch (one chart per row?): leave it out"});
  for (const auto& [flag, value] : {std::pair{"--model", &opts.model}, std::pair{"--integrator", &opts.integrator}})
    if (!value->empty())
      problems.push_back({"", flag,
                          "does not apply to --batch: set it in the scene's [solver] table (or --set solver." +
                              std::string(flag + 2) + "=...)"});
  if (opts.explain)
    problems.push_back({"", "--explain", "does not apply to --batch (one ladder per row): run sink on one site"});
  if (opts.threads < 0 || opts.threads > 256)
    problems.push_back({"", "--threads", "= " + std::to_string(opts.threads) + " violates 0 <= threads <= 256"});
  // The results must not overwrite an input: the sites, the scene or the calibration.
  const auto clashes =
      outputs_among_inputs({opts.scene.scene, opts.batch, opts.calibration}, {{"--out", opts.out_csv}});
  for (auto p : clashes) {
    if (p.message.find("is an input run") != std::string::npos)
      p.message = "= '" + opts.out_csv + "' is an input of the batch: writing it would destroy it";
    problems.push_back(p);
  }
  if (!opts.record_law.empty() && !motion::find_record_law(opts.record_law))
    problems.push_back({"", "--record-law",
                        "= '" + opts.record_law + "' is not a record law: one of " + motion::record_law_choices()});
  io::LoadedScene loaded = load_reporting(opts.scene, std::move(problems), opts.motion);
  loaded.record_law = opts.record_law;  // rows under a record (the scene's, --motion's or a shaking.record column)
  if (!opts.calibration.empty()) io::apply_calibration(loaded, io::read_calibration(opts.calibration));
  apply_tolerance_flag(loaded.solver, opts.tolerance);
  io::check_writable(opts.out_csv);

  io::BatchOptions bo;
  bo.id_column = opts.id_column;
  warn_if_oversubscribed("--threads", opts.threads);
  bo.threads = opts.threads > 0 ? opts.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ProgressBar bar(!opts.no_progress && !opts.scene.json);
  std::size_t total = 0;
  if (bar.enabled()) total = io::count_batch_rows(opts.batch);
  bo.progress = [&](std::size_t done) {
    if (!bar.enabled()) return;
    const double wall = bar.elapsed(), fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
    const int width = 30, filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
    std::string text = "sink --batch [" + std::string(static_cast<std::size_t>(filled), '#') +
                       std::string(static_cast<std::size_t>(width - filled), '.') + "] " + std::to_string(done) +
                       " / " + std::to_string(total) + " rows  " +
                       fmt(static_cast<double>(done) / std::max(wall, 1e-9), 3) + " rows/s";
    if (fraction > 0.01 && fraction < 1.0) text += "  ETA " + fmt(wall * (1.0 - fraction) / fraction, 3) + " s";
    bar.line(text);
  };
  const io::BatchSummary s = io::run_batch(loaded, opts.batch, opts.out_csv, bo);
  bar.done();
  if (opts.scene.json) {
    io::JsonObject j;
    j.add("scene", s.scene)
        .add("sites", s.input)
        .add("out", s.output)
        .add("rows", static_cast<long>(s.rows))
        .add("analytic", static_cast<long>(s.analytic))
        .add("integrated", static_cast<long>(s.integrated))
        .add("rigid", static_cast<long>(s.rigid))
        .add("hl", static_cast<long>(s.hl))
        .add("gel", static_cast<long>(s.gel))
        .add("threads", static_cast<long>(s.threads))
        .add("wall_s", bar.elapsed());
    out << j.str() << "\n";
  } else {
    out << s.summary();
  }
  return 0;
}

}  // namespace liquefy::cli
