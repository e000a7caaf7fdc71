#include "dem_job.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/output.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

dem::Bed cached_or_packed_bed(const dem::DemScene& scene, const std::string& cache_dir, int threads,
                              const JobProgress& progress) {
  const std::string cache = io::bed_cache_path(cache_dir.empty() ? io::default_cache_dir() : cache_dir, scene);
  if (auto bed = io::load_cached_bed(cache)) return std::move(*bed);
  dem::Bed bed = dem::pack_bed(scene, threads, [&](const std::string& stage, double t, double frac) {
    if (progress) progress(stage, t, 0, frac);
  });
  io::save_cached_bed(cache, bed);
  return bed;
}

DemJobResult run_dem_job(const DemJob& job, const std::function<dem::Bed()>& bed, const JobProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const dem::DemScene& scene = *job.scene;
  const auto& shake = job.shake;
  auto stage_progress = [&](const std::string& stage, double t, double frac) {
    if (progress) progress(stage, t, 0, frac);
  };

  // What a killed earlier attempt left half-written beside this job's outputs goes first.
  for (const auto* p : {&job.checkpoint, &job.out_csv, &job.plot_png})
    if (!p->empty()) io::remove_stale_temporaries(*p);

  // The run: resumed from its checkpoint, or from the packed bed.
  DemJobResult res;
  std::optional<dem::DemRun> run;
  if (!job.checkpoint.empty()) run = io::load_checkpoint(job.checkpoint, scene, shake, job.threads);
  res.resumed = run.has_value();
  if (!run) run.emplace(scene, bed(), shake, job.threads, stage_progress);
  // A bed or intruder still moving when shaking starts makes its own sinking: not a run of
  // the shaking asked for (its h0 is a moving intruder's), unless the user says otherwise.
  if (const auto& rest = run->rest(); !rest.rested && !job.allow_unrested)
    throw NumericalError("dem", "settle intruder", "not at rest", run->engine().time(),
                         rest.str() + ", with dem.settle_time = " + fmt(scene.settle_time) + " s and dem.rest_energy = " +
                             fmt(scene.rest_energy) + ": give it longer with --set dem.settle_time=SECONDS, or pass "
                             "--allow-unrested to shake it anyway, marked rest: rested = false in its CSV");
  // Settled and about to shake: the first point a killed run can resume from.
  if (!res.resumed && !job.checkpoint.empty()) io::save_checkpoint(job.checkpoint, *run);

  // Shake in chunks: progress, VTK frames and checkpoints between them.
  const double chunk = std::min(job.vtk_every, std::max(0.001, shake.duration / 200.0));
  double next_frame = run->shake_time(), last_ckpt = elapsed();
  int frame = static_cast<int>(std::lround(run->shake_time() / job.vtk_every));
  const double wall_height = 2.0 * run->summary().water_level;
  const double shake_wall0 = elapsed();
  const long shake_step0 = run->engine().step_count();
  while (!run->done() && !res.failure) {
    if (!job.vtk_dir.empty() && run->shake_time() >= next_frame - 1e-12) {
      io::write_vtk_frame(job.vtk_dir, frame++, run->engine(), wall_height);
      next_frame += job.vtk_every;
    }
    // Up to the next chunk, or the next VTK frame if that comes first.
    const double to_frame = next_frame - run->shake_time();
    res.failure = run->advance(!job.vtk_dir.empty() && to_frame > 1e-12 ? std::min(chunk, to_frame) : chunk);
    if (progress) progress("shaking", run->shake_time(), shake.duration, run->shake_time() / shake.duration);
    if (!job.checkpoint.empty() && elapsed() - last_ckpt > job.checkpoint_every) {
      io::save_checkpoint(job.checkpoint, *run);
      last_ckpt = elapsed();
    }
  }
  if (!job.vtk_dir.empty() && !res.failure) io::write_vtk_frame(job.vtk_dir, frame, run->engine(), wall_height);

  // Classification by the paper's criteria: chi from the recorded rows, the acceleration
  // s.d. from the run's own statistic (the velocity sampled every 1e-4 s, differenced over
  // dem.accel_window, from one window after shaking starts: run.hpp, accel.hpp), so the
  // regime does not depend on output_interval (DESIGN.md, trap 1).
  const auto& rows = run->rows();
  std::vector<double> chi;
  for (const auto& r : rows) chi.push_back(r.chi);
  res.summary = run->summary();
  res.cls = analysis::classify_run_sd(chi, res.summary.accel.sd);
  res.cls.accel_from_run = true;
  // The CSV's ay column is still the velocity differenced over the window on the rows.
  const double window = std::max(scene.accel_window, scene.output_interval);
  res.wall_s = elapsed();
  res.shake_wall_s = res.wall_s - shake_wall0;
  // Speed of the shaking stage alone (packing and settling excluded): the figure to compare.
  res.shake_rate = static_cast<double>((run->engine().step_count() - shake_step0) *
                                       static_cast<long>(run->engine().particles().size())) /
                   std::max(1e-9, res.shake_wall_s);

  const auto& s = res.summary;
  res.header = {
      "scene: " + job.scene_source, "seed: " + std::to_string(scene.seed),
      "shaking: amplitude_m = " + fmt(shake.amplitude, 9) + ", frequency_Hz = " + fmt(shake.frequency, 9) +
          ", duration_s = " + fmt(shake.duration, 9) + ", gamma = " + fmt(s.gamma, 6) + ", pgv_m_s = " + fmt(s.pgv, 6),
      "bed: count = " + std::to_string(scene.count) + ", porosity = " + fmt(s.porosity, 6) +
          ", water_level_m = " + fmt(s.water_level, 9) + ", saturated = " + (scene.saturated ? "true" : "false"),
      "intruder: radius_m = " + fmt(scene.intruder_radius, 9) + ", density_kg_m3 = " + fmt(scene.intruder_density, 9) +
          ", h0_m = " + fmt(s.h0, 9) + ", h0_level_m = " + fmt(s.h0_level, 9) +
          ", h_iso_m = " + (s.h_iso ? fmt(*s.h_iso, 9) : "none"),
      "h: h_m and h0_m below the bed surface beside the intruder (the mean highest grain centre in columns 2 r_mean "
      "wide from 1 to 3 intruder radii either side of its centre); h_level_m and h0_level_m below the fixed water level",
      "rest: rested = " + std::string(s.rest.rested ? "true" : "false") + ", intruder_ke_J = " + fmt(s.rest.intruder_ke, 6) +
          ", intruder_threshold_J = " + fmt(s.rest.intruder_threshold, 6) + ", grains_ke_J = " + fmt(s.rest.grains_ke, 6) +
          ", grains_threshold_J = " + fmt(s.rest.grains_threshold, 6) + ", settle_time_s = " + fmt(s.rest.settle_time, 6) +
          ", packing_rows_unrested = " +
          (s.rest.packing_unrested_rows < 0 ? std::string("unknown") : std::to_string(s.rest.packing_unrested_rows)),
      std::string("floor_moves: ") + (scene.floor_moves ? "true" : "false (lateral walls only)"),
      "dt_s = " + fmt(s.dt, 6) + ", output_interval_s = " + fmt(scene.output_interval, 6) +
          ", accel_window_s = " + fmt(window, 6)};
  {
    // The G.E.L. statistic (analyze, phase and fit read sd_m_s2 from here), then its
    // sensitivity to the window: sd_<W>ms_m_s2 over a window of W ms.
    const auto& a = s.accel;
    // sd_m_s2 to 17 digits, so what analyze reads back classifies exactly as this run did.
    std::string line = "accel: sd_m_s2 = " + fmt(a.sd, 17) + ", sample_s = " + fmt(a.sample_interval, 6) +
                       ", window_s = " + fmt(a.window, 6) + ", accelerations = " + std::to_string(a.accelerations);
    for (std::size_t k = 0; k < a.windows.size(); ++k)
      line += ", sd_" + std::to_string(std::lround(1000.0 * a.windows[k])) + "ms_m_s2 = " + fmt(a.sds[k], 9);
    res.header.push_back(line);
  }
  if (res.failure) res.header.push_back("stopped early: " + res.failure->str());
  if (job.extra_header)
    for (auto& line : job.extra_header(res)) res.header.push_back(std::move(line));
  if (!job.out_csv.empty()) io::write_dem_csv(job.out_csv, rows, res.header);
  if (!job.plot_png.empty()) {
    std::vector<double> t, box;
    for (const auto& r : rows) t.push_back(r.t), box.push_back(r.box_x);
    // With dem.floor_moves the floor shakes with the lateral walls: the whole box moves.
    const std::string moving = scene.floor_moves ? "box x (m): lateral walls and floor" : "box x (m): lateral walls (floor fixed)";
    io::plot_panels(job.plot_png,
                    job.scene_source + "\nGamma = " + fmt(s.gamma, 3) + ", f = " + fmt(shake.frequency, 3) +
                        " Hz: " + std::string(physics::regime_names.name(res.cls.regime)),
                    t, "t (s)",
                    {{"chi (1), normalized emerged volume", io::KeyPlace::none, {{"chi(t)", chi}}},
                     {moving, io::KeyPlace::none, {{"box displacement", box}}}});
  }
  if (!res.failure && !job.checkpoint.empty()) {
    std::error_code ec;
    fs::remove(job.checkpoint, ec);
  }
  return res;
}

}  // namespace liquefy::cli
