#include "liquefy/io/fit_request.hpp"

#include "liquefy/io/calibration.hpp"

namespace liquefy::io {

namespace {
void set_range(fit::ParameterRange& r, const std::optional<std::pair<double, double>>& range) {
  if (range) r.lower = range->first, r.upper = range->second;
}
}  // namespace

fit::FitOptions fit_options(const FitRequest& q, const std::function<std::string(std::string_view)>& key,
                            std::vector<ConfigProblem>& problems) {
  fit::FitOptions f;
  if (auto m = sinking::model_names.parse(q.model))
    f.model = *m;
  else
    problems.push_back(
        {"", key("model"), "= '" + q.model + "' is not a model: one of " + sinking::model_names.choices()});
  if (auto m = fit::fit_method_names.parse(q.optimizer))
    f.method = *m;
  else
    problems.push_back({"", key("optimizer"),
                        "= '" + q.optimizer + "' is not an optimizer: one of " + fit::fit_method_names.choices()});
  f.fit_exponent = q.fit_exponent;
  f.fit_depth_factor = q.fit_depth_factor;
  f.depth_factor_per_run = q.depth_factor_per_run;
  if (q.initial) {
    const auto c = read_calibration(*q.initial);
    f.constant.initial = c.drag.constant;
    f.pgv_exponent.initial = c.drag.pgv_exponent;
    f.pgv_reference = c.drag.pgv_reference;
    f.final_depth_factor.initial = c.final_depth_factor;
  }
  if (q.constant) f.constant.initial = *q.constant;
  if (q.exponent) f.pgv_exponent.initial = *q.exponent;
  if (q.factor) f.final_depth_factor.initial = *q.factor;
  set_range(f.constant, q.constant_range);
  set_range(f.pgv_exponent, q.exponent_range);
  set_range(f.final_depth_factor, q.factor_range);
  f.optimizer.algorithm = q.algorithm;
  f.optimizer.max_evaluations = q.max_evaluations;
  f.least_squares.max_evaluations = q.max_evaluations;
  f.optimizer.x_rel_tol = q.x_rel_tol;
  f.optimizer.f_rel_tol = q.f_rel_tol;
  f.leave_one_out = q.leave_one_out;
  f.compare_nlopt_from_start = q.compare_from_start;
  f.record_law = q.record_law;
  f.threads = q.threads;
  // FitOptions keys a range's problems by its field (`pgv_exponent.bounds`); the request
  // sets it from its own fields (`exponent_range`), which the front end spells.
  static const std::pair<std::string_view, std::string_view> request_field[] = {
      {"constant.initial", "constant"},         {"constant.bounds", "constant_range"},
      {"pgv_exponent.initial", "exponent"},     {"pgv_exponent.bounds", "exponent_range"},
      {"final_depth_factor.initial", "factor"}, {"final_depth_factor.bounds", "factor_range"}};
  for (auto& p : f.problems()) {
    std::string_view field = p.key;
    for (const auto& [option, request] : request_field)
      if (field == option) field = request;
    p.key = key(field);
    problems.push_back(std::move(p));
  }
  return f;
}

}  // namespace liquefy::io
