// liquefy: drained soil liquefaction under earthquake shaking. main() only wires the
// subcommands and maps errors to exit codes: 0 ok, 2 usage or bad input, 3 numerical
// failure, 4 file I/O, 1 anything else.
#include <gsl/gsl_errno.h>

#include <iostream>

#include "commands.hpp"
#include "interrupt.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy_build_info.hpp"

int main(int argc, char** argv) {
  using namespace liquefy;
  gsl_set_error_handler_off();  // GSL return codes are checked; never abort()
  cli::install_interrupt_handlers();

  CLI::App app{"liquefy " LIQUEFY_VERSION ": sinking of buildings in liquefied soil (SI units)"};
  // "liquefy 0.1.0 (commit 93d3d36a1b2c, Release)": the commit and build type from configure time.
  app.set_version_flag("--version", std::string("liquefy " LIQUEFY_VERSION " (commit " LIQUEFY_GIT_COMMIT
                                                ", " LIQUEFY_BUILD_TYPE ")"));
  app.require_subcommand(1);
  cli::ThresholdsOptions thresholds;
  cli::SinkCommandOptions sink;
  cli::setup_thresholds(app, thresholds);
  cli::setup_sink(app, sink);
  cli::DemCommandOptions dem;
  cli::setup_dem(app, dem);
  cli::SweepCommandOptions sweep;
  cli::setup_sweep(app, sweep);
  cli::FitCommandOptions fit;
  cli::setup_fit(app, fit);
  cli::AnalyzeOptions analyze;
  cli::setup_analyze(app, analyze);
  cli::PhaseOptions phase;
  cli::setup_phase(app, phase);
  cli::ChartCommandOptions chart;
  cli::setup_chart(app, chart);
  cli::MotionCommandOptions motion;
  cli::setup_motion(app, motion);
  cli::LessonOptions lesson;
  cli::setup_lesson(app, lesson);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "liquefy: error: " << cli::explain_parse_error(app, e, std::vector<std::string>(argv + 1, argv + argc)) << "\n"
              << "run 'liquefy " << (app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name() + " ")
              << "--help' for usage\n";
    return 2;
  }

  try {
    if (app.got_subcommand("thresholds")) return cli::run_thresholds(thresholds, std::cout);
    if (app.got_subcommand("sink")) return cli::run_sink_command(sink, std::cout);
    if (app.got_subcommand("dem")) return cli::run_dem(dem, std::cout);
    if (app.got_subcommand("sweep")) return cli::run_sweep(sweep, std::cout);
    if (app.got_subcommand("fit")) return cli::run_fit(fit, std::cout);
    if (app.got_subcommand("analyze")) return cli::run_analyze(analyze, std::cout);
    if (app.got_subcommand("phase")) return cli::run_phase(phase, std::cout);
    if (app.got_subcommand("chart")) return cli::run_chart(chart, std::cout);
    if (app.got_subcommand("motion")) return cli::run_motion(motion, std::cout);
    if (app.got_subcommand("lesson")) return cli::run_lesson(lesson, std::cout);
  } catch (const cli::Interrupted& e) {
    std::cerr << "liquefy: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems()) std::cerr << "liquefy: error: " << p.str() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    std::cerr << "liquefy: numerical failure: " << e.what() << "\n";
    return 3;
  } catch (const IoError& e) {
    std::cerr << "liquefy: I/O error: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "liquefy: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
