#include "dem_job.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "interrupt.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/run_header.hpp"

namespace liquefy::cli {
namespace fs = std::filesystem;

dem::Bed cached_or_packed_bed(const dem::DemScene& scene, const std::string& cache_dir, int threads,
                              const JobProgress& progress) {
  const std::string cache = io::bed_cache_path(cache_dir.empty() ? io::default_cache_dir() : cache_dir, scene);
  if (auto bed = io::load_cached_bed(cache)) return std::move(*bed);
  dem::Bed bed = dem::pack_bed(scene, threads, [&](const std::string& stage, double t, double frac) {
    if (const int sig = interrupt_signal())
      throw Interrupted(sig, "interrupted (" + signal_name(sig) +
                                 ") while packing the bed: nothing to save; it is packed anew next time");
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
    if (const int sig = interrupt_signal())
      throw Interrupted(sig, "interrupted (" + signal_name(sig) +
                                 ") while the intruder settled: nothing to save yet; "
                                 "the run starts again from its packed bed");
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
                         rest.str() + ", with dem.settle_time = " + fmt(scene.settle_time) +
                             " s and dem.rest_energy = " + fmt(scene.rest_energy) +
                             ": give it longer with --set dem.settle_time=SECONDS, or pass "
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
  while (!run->done() && !res.failure && !interrupt_signal()) {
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
  const int interrupted = run->done() || res.failure ? 0 : interrupt_signal();
  if (interrupted && !job.checkpoint.empty()) io::save_checkpoint(job.checkpoint, *run);
  if (!job.vtk_dir.empty() && !res.failure && !interrupted)
    io::write_vtk_frame(job.vtk_dir, frame, run->engine(), wall_height);

  res.summary = run->summary();
  const auto& s = res.summary;
  const auto& rows = run->rows();
  res.wall_s = elapsed();
  res.shake_wall_s = res.wall_s - shake_wall0;
  // Speed of the shaking stage alone (packing and settling excluded): the figure to compare.
  res.shake_rate = static_cast<double>((run->engine().step_count() - shake_step0) *
                                       static_cast<long>(run->engine().particles().size())) /
                   std::max(1e-9, res.shake_wall_s);

  // The run as its CSV will say it (io/run_header.hpp writes it), and as analyze reads it.
  analysis::Trajectory record;
  record.source = job.out_csv;
  auto& h = record.header;
  h.source = job.out_csv;
  h.scene = job.scene_source;
  h.seed = scene.seed;
  h.amplitude = shake.amplitude, h.frequency = shake.frequency, h.duration = shake.duration;
  h.gamma = s.gamma, h.pgv = s.pgv;
  h.count = scene.count, h.porosity = s.porosity, h.water_level = s.water_level, h.saturated = scene.saturated;
  h.radius = scene.intruder_radius, h.density = scene.intruder_density;
  h.h0 = s.h0, h.h0_level = s.h0_level, h.h_iso = s.h_iso, h.h_iso_given = true;
  h.rest =
      analysis::RunRest{s.rest.rested,
                        s.rest.intruder_ke,
                        s.rest.intruder_threshold,
                        s.rest.grains_ke,
                        s.rest.grains_threshold,
                        s.rest.settle_time,
                        s.rest.packing_unrested_rows < 0 ? std::nullopt : std::optional(s.rest.packing_unrested_rows)};
  h.floor_moves = scene.floor_moves;
  // The CSV's ay column is the velocity differenced over the window on the rows.
  h.dt = s.dt, h.output_interval = scene.output_interval;
  h.accel_window = std::max(scene.accel_window, scene.output_interval);
  h.accel = analysis::RunAccel{
      s.accel.sd, s.accel.sample_interval, s.accel.window, s.accel.accelerations, s.accel.windows, s.accel.sds};
  h.motion = job.motion;
  if (res.failure) h.stopped_early = res.failure->str();
  const std::string resume = job.checkpoint.empty()
                                 ? "it has no checkpoint (--checkpoint FILE keeps one): rerun to redo it"
                                 : "rerun the same command to resume from " + job.checkpoint;
  if (interrupted)
    h.stopped_early = "interrupted (" + signal_name(interrupted) + ") at t = " + fmt(run->shake_time(), 4) + " s of " +
                      fmt(shake.duration, 4) + " s; " + resume;
  h.effective_scene = io::make_effective_scene(io::effective_scene_toml(scene, shake, s.porosity));
  for (const auto& r : rows) {
    record.t.push_back(r.t);
    record.h.push_back(r.h);
    record.chi.push_back(r.chi);
    record.ay.push_back(r.ay);
  }
  // Classification by the paper's criteria, the same function analyze uses: chi from the
  // recorded rows, the acceleration s.d. from the run's own statistic (the velocity sampled
  // every 1e-4 s, differenced over dem.accel_window, from one window after shaking starts:
  // run.hpp, accel.hpp), so the regime does not depend on output_interval (DESIGN.md, trap 1);
  // too_short when it shook for less than one period.
  res.cls = analysis::classify_trajectory(record);

  res.header = io::run_header_lines(h);
  if (job.extra_header)
    for (auto& line : job.extra_header(res)) res.header.push_back(std::move(line));
  const bool write_files = !interrupted || job.partial_on_interrupt;
  if (write_files && !job.out_csv.empty()) io::write_dem_csv(job.out_csv, rows, res.header);
  if (write_files && !job.plot_png.empty()) {
    std::vector<double> t, box;
    for (const auto& r : rows) t.push_back(r.t), box.push_back(r.box_x);
    // The title names the scene as the run had it (after --set), not the file it started from.
    io::LoadedScene described;
    described.dem = scene;
    // With dem.floor_moves the floor shakes with the lateral walls: the whole box moves.
    const std::string moving =
        scene.floor_moves ? "box x (m): lateral walls and floor" : "box x (m): lateral walls (floor fixed)";
    io::plot_panels(job.plot_png,
                    io::describe_scene(described) + "\nGamma = " + fmt(s.gamma, 3) +
                        ", f = " + fmt(shake.frequency, 3) + " Hz: " + res.cls.label(),
                    t, "t (s)",
                    {{"chi (1), normalized emerged volume", io::KeyPlace::none, {{"chi(t)", record.chi}}},
                     {moving, io::KeyPlace::none, {{"box displacement", box}}}});
  }
  if (interrupted)
    throw Interrupted(interrupted, "interrupted (" + signal_name(interrupted) + ") at t = " +
                                       fmt(run->shake_time(), 4) + " s of " + fmt(shake.duration, 4) + " s of shaking" +
                                       (job.partial_on_interrupt && !job.out_csv.empty()
                                            ? ": the trajectory so far is in " + job.out_csv
                                            : std::string()) +
                                       "; " + resume);
  if (!res.failure && !job.checkpoint.empty()) {
    std::error_code ec;
    fs::remove(job.checkpoint, ec);
  }
  return res;
}

}  // namespace liquefy::cli
