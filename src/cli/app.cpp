// The `liquefy` command line (app.hpp): every subcommand's options, the parse, the dispatch and
// the exit codes, in one function that a test can call.
#include "app.hpp"

#include "commands.hpp"
#include "interrupt.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy_build_info.hpp"

namespace liquefy::cli {

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app{"liquefy " LIQUEFY_VERSION ": sinking of buildings in liquefied soil (SI units)"};
  // "liquefy 0.1.0 (commit 93d3d36a1b2c, Release)": the commit and build type from configure time.
  app.set_version_flag(
      "--version", std::string("liquefy " LIQUEFY_VERSION " (commit " LIQUEFY_GIT_COMMIT ", " LIQUEFY_BUILD_TYPE ")"));
  app.name("liquefy");  // parsed from a vector, CLI11 has no argv[0] to name it by
  app.require_subcommand(1);
  ThresholdsOptions thresholds;
  SinkCommandOptions sink;
  setup_thresholds(app, thresholds);
  setup_sink(app, sink);
  DemCommandOptions dem;
  setup_dem(app, dem);
  SweepCommandOptions sweep;
  setup_sweep(app, sweep);
  FitCommandOptions fit;
  setup_fit(app, fit);
  AnalyzeOptions analyze;
  setup_analyze(app, analyze);
  PhaseOptions phase;
  setup_phase(app, phase);
  ChartCommandOptions chart;
  setup_chart(app, chart);
  MotionCommandOptions motion;
  setup_motion(app, motion);
  LessonOptions lesson;
  setup_lesson(app, lesson);

  try {
    // CLI11 parses a reversed vector (it pops from the back).
    app.parse(std::vector<std::string>(args.rbegin(), args.rend()));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e, out, err);  // --help, --version
    err << "liquefy: error: " << explain_parse_error(app, e, args) << "\n"
        << "run 'liquefy " << (app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name() + " ")
        << "--help' for usage\n";
    return 2;
  }

  try {
    if (app.got_subcommand("thresholds")) return run_thresholds(thresholds, out);
    if (app.got_subcommand("sink")) return run_sink_command(sink, out);
    if (app.got_subcommand("dem")) return run_dem(dem, out);
    if (app.got_subcommand("sweep")) return run_sweep(sweep, out);
    if (app.got_subcommand("fit")) return run_fit(fit, out);
    if (app.got_subcommand("analyze")) return run_analyze(analyze, out);
    if (app.got_subcommand("phase")) return run_phase(phase, out);
    if (app.got_subcommand("chart")) return run_chart(chart, out);
    if (app.got_subcommand("motion")) return run_motion(motion, out);
    if (app.got_subcommand("lesson")) return run_lesson(lesson, out);
  } catch (const Interrupted& e) {
    err << "liquefy: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems()) err << "liquefy: error: " << p.str() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    err << "liquefy: numerical failure: " << e.what() << "\n";
    return 3;
  } catch (const IoError& e) {
    err << "liquefy: I/O error: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    err << "liquefy: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}

}  // namespace liquefy::cli
