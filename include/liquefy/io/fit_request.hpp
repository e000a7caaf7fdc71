// What a user asks of a drag fit, as the command line's flags and Python's keywords give it:
// the model and optimizer by name, start values and ranges where given, a calibration file
// to start from. One translation into fit::FitOptions for both, so that a new fit option is
// added once and both front ends report its problems alike.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/fit/drag_fit.hpp"

namespace liquefy::io {

struct FitRequest {
  std::string model = "inertial";       // sinking::model_names
  std::string optimizer = "lm";         // fit::fit_method_names: lm | nlopt
  std::string algorithm = "LN_BOBYQA";  // nlopt's algorithm
  std::optional<std::string> initial;   // a calibration file whose values are the start
  bool fit_exponent = false, fit_depth_factor = false, depth_factor_per_run = false;
  std::optional<double> constant, exponent, factor;  // start values (m, 1, 1), over `initial`'s
  std::optional<std::pair<double, double>> constant_range, exponent_range, factor_range;  // lower, upper
  int max_evaluations = 5000;  // fit::default_fit_optimizer()'s: enough for a factor per run of ~15 runs
  double x_rel_tol = 1e-8, f_rel_tol = 1e-12;
  bool leave_one_out = true;
  bool compare_from_start = false;  // the comparison's NLopt fits from the start values too
  std::string record_law = std::string(motion::default_record_law);  // record-driven runs' law
  int threads = 0;                                                   // runs evaluated side by side (0: all cores)
};

// The fit's options from a request (reading `initial`: an IoError or ConfigError of that file
// propagates). Every problem with the request, the model's and optimizer's names and those of
// FitOptions::problems, is appended to `problems` under `key(field)`: the field's name as its
// front end spells it ("depth_factor_per_run" -> "--depth-factor-per-run" on the command line).
fit::FitOptions fit_options(const FitRequest& request, const std::function<std::string(std::string_view)>& key,
                            std::vector<ConfigProblem>& problems);

}  // namespace liquefy::io
