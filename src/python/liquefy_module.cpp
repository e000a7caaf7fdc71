// The Python module `liquefy` (pybind11): the library's scene reader, thresholds, sinking,
// batches of sites, the analysis and calibration of measured runs and small DEM runs, never
// the CLI's text. Errors are the library's, as Python exceptions with the same messages:
// ConfigError (with .problems: where, key, message), NumericalError, IoError, all subclasses
// of liquefy.Error. The GIL is released while the library computes; a progress callback
// takes it back only for its own call.
#include <gsl/gsl_errno.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "liquefy/analysis/half_life.hpp"
#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/dem/run.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/analyzed_runs.hpp"
#include "liquefy/io/batch.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/dem_output.hpp"
#include "liquefy/io/dem_shaking.hpp"
#include "liquefy/io/fit_request.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/reference_runs.hpp"
#include "liquefy/io/run_paths.hpp"
#include "liquefy/io/scene_keys.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace py = pybind11;
using namespace liquefy;

namespace {

// The report and the scene it came from (named in the CSV header).
struct Result : sinking::SinkReport {
  std::string source;
};

// A number as the scene reader reads it back exactly.
std::string number_text(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // a float key stays a float
  return s;
}

// A Python value as the TOML text of an override or a scene key.
std::string toml_value(const py::handle& v, bool quote_strings) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return std::to_string(v.cast<long long>());
  if (py::isinstance<py::float_>(v)) return number_text(v.cast<double>());
  if (py::isinstance<py::str>(v)) {
    const auto s = v.cast<std::string>();
    if (!quote_strings) return s;  // --set reads a bare word as a string
    std::string q = "\"";
    for (const char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      q += c;
    }
    return q + "\"";
  }
  throw py::type_error("a scene value must be a bool, int, float or str, not " +
                       py::str(py::type::of(v)).cast<std::string>());
}

std::vector<std::string> override_strings(const py::dict& overrides) {
  std::vector<std::string> out;
  for (const auto& [k, v] : overrides) out.push_back(py::str(k).cast<std::string>() + "=" + toml_value(v, false));
  return out;
}

// {"medium": {"porosity": 0.4, ...}, ...}: the TOML file's tables and keys.
std::string toml_from_dict(const py::dict& scene) {
  std::string text;
  for (const auto& [table, keys] : scene) {
    if (!py::isinstance<py::dict>(keys))
      throw py::type_error("scene dict: '" + py::str(table).cast<std::string>() + "' must be a dict of keys");
    text += "[" + py::str(table).cast<std::string>() + "]\n";
    for (const auto& [k, v] : keys.cast<py::dict>())
      text += py::str(k).cast<std::string>() + " = " + toml_value(v, true) + "\n";
  }
  return text;
}

py::object opt(const std::optional<double>& x) { return x ? py::object(py::float_(*x)) : py::object(py::none()); }

py::array_t<double> array(const std::vector<double>& x) {
  py::array_t<double> a(static_cast<py::ssize_t>(x.size()));
  std::copy(x.begin(), x.end(), a.mutable_data());
  return a;
}

py::dict thresholds(const io::LoadedScene& loaded) {
  const auto& s = loaded.scene;
  physics::Thresholds t;
  {
    py::gil_scoped_release release;
    t = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  }
  const double g = standard_gravity;
  py::dict d;
  d["scene"] = loaded.source;
  d["saturated"] = s.medium.saturated;
  d["rho_eff"] = t.rho_eff;
  d["gamma_hl"] = t.gamma_hl;
  d["gamma_gel"] = t.gamma_gel;
  d["gamma_gel_immersed"] = t.gamma_gel_immersed;
  d["pga_hl"] = t.gamma_hl * g;
  d["pga_gel"] = t.gamma_gel * g;
  d["pga_gel_immersed"] = t.gamma_gel_immersed * g;
  if (s.shaking) {
    const auto m = physics::regime_margin(s.shaking->gamma(), t);
    d["gamma"] = s.shaking->gamma();
    d["pga"] = s.shaking->pga();
    d["regime"] = std::string(physics::regime_names.name(m.regime));
    d["nearest_boundary"] = std::string(m.nearest);
    d["margin"] = m.margin;
  }
  return d;
}

// What `liquefy sink` runs, with the keyword arguments in place of its flags.
Result sink(const io::LoadedScene& loaded, const std::optional<std::string>& model,
            const std::optional<std::string>& integrator, const std::optional<double>& tolerance) {
  std::vector<ConfigProblem> problems;
  if (model && *model != "auto" && !sinking::model_names.parse(*model))
    problems.push_back(
        {"", "model", "= '" + *model + "' is not a model: one of auto | " + sinking::model_names.choices()});
  if (integrator && *integrator != "auto" && !sinking::find_integrator(*integrator))
    problems.push_back(
        {"", "integrator",
         "= '" + *integrator + "' is not an integrator: one of auto | " + sinking::integrator_choices()});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  auto solver = loaded.solver;
  if (model) solver.model = *model, solver.model_origin = {"", "model"};
  if (integrator) solver.integrator = *integrator, solver.integrator_origin = {"", "integrator"};
  if (tolerance) {
    solver.tolerance = *tolerance;
    for (const auto& p : solver.problems())
      if (p.key == "tolerance") throw ConfigError("", "tolerance", p.message);
  }
  Result report;
  report.source = loaded.source;
  {
    py::gil_scoped_release release;
    try {
      static_cast<sinking::SinkReport&>(report) = sinking::run_sink(loaded.scene, solver);
    } catch (const ConfigError& e) {
      // As the CLI: a problem of the scene without a place of its own is the file's.
      auto ps = e.problems();
      for (auto& p : ps)
        if (p.where.empty() && p.key != "model" && p.key != "integrator" && p.key != "tolerance")
          p.where = loaded.source;
      throw ConfigError(std::move(ps));
    }
  }
  if (!sinking::is_success(report.result.status))
    throw NumericalError(report.choice.integrator, "integrate",
                         std::string(sinking::status_names.name(report.result.status)), report.result.t_reached,
                         report.result.message);
  return report;
}

// ---- progress callbacks --------------------------------------------------------------------
// A Python callable the library calls back while it computes with the GIL released: the GIL
// is taken only for the call. An exception the callable raises is kept, and Stop (which is no
// liquefy::Error, so no library catch that reports Errors swallows it) unwinds the run through
// its RAII owners; the caller then raises the kept Python exception.
struct Stop : std::exception {
  [[nodiscard]] const char* what() const noexcept override { return "stopped by the progress callback"; }
};

class Progress {
 public:
  explicit Progress(py::object fn) : fn_(std::move(fn)) {}
  Progress(const Progress&) = delete;
  ~Progress() {
    py::gil_scoped_acquire gil;  // the kept exception and the callable are Python objects
    error_.reset();
    fn_ = py::object();
  }
  [[nodiscard]] bool enabled() const { return !fn_.is_none(); }
  // stage: what is running; fraction: of the whole call, in [0, 1].
  void operator()(const std::string& stage, double fraction) {
    if (!enabled()) return;
    py::gil_scoped_acquire gil;
    try {
      fn_(stage, std::clamp(fraction, 0.0, 1.0));
    } catch (py::error_already_set& e) {
      error_ = std::move(e);
      throw Stop();
    }
  }
  // With the GIL held, after the run: the callback's exception, if it stopped the run.
  void rethrow() {
    if (error_) {
      py::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
  }

 private:
  py::object fn_;
  std::optional<py::error_already_set> error_;
};

// Runs `f` with the GIL released; a Stop from the callback becomes its Python exception.
template <class F>
auto without_gil(Progress& progress, F&& f) {
  try {
    py::gil_scoped_release release;
    return f();
  } catch (const Stop&) {
    progress.rethrow();
    throw;  // unreachable: Stop is thrown only after an exception was kept
  }
}

std::vector<std::string> path_list(const py::object& paths) {
  auto fspath = py::module_::import("os").attr("fspath");
  std::vector<std::string> out;
  if (py::isinstance<py::str>(paths) || py::hasattr(paths, "__fspath__")) {
    out.push_back(py::str(fspath(paths)).cast<std::string>());
    return out;
  }
  for (const auto& p : paths) out.push_back(py::str(fspath(p)).cast<std::string>());
  return out;
}

py::list opt_list(const std::vector<std::optional<double>>& v) {
  py::list l;
  for (const auto& x : v) l.append(opt(x));
  return l;
}

// ---- batch ---------------------------------------------------------------------------------
// A dict of columns as the CSV `sink --batch` reads: the numbers written in their shortest
// exact form (std::to_chars: they read back as the same doubles), so every row is checked and
// evaluated by the batch engine itself, with its messages. Rows are named as the lines of
// that CSV would be, "<table>:N" with N = row index + 2 (the header is line 1).
constexpr const char* table_name = "<table>";

struct Column {
  std::string name;
  py::array_t<double, py::array::c_style | py::array::forcecast> numbers;  // numeric columns
  std::vector<std::string> text;                                           // the others
  bool is_bool = false, is_number = false;
  std::vector<char> bools;
};

std::vector<Column> table_columns(const py::dict& table, std::size_t& rows) {
  auto np = py::module_::import("numpy");
  std::vector<Column> cols;
  std::vector<ConfigProblem> problems;
  std::optional<std::size_t> n;
  for (const auto& [k, v] : table) {
    Column c;
    c.name = py::str(k).cast<std::string>();
    py::array a = np.attr("asarray")(v);
    if (a.ndim() != 1) {
      problems.push_back(
          {table_name, c.name, "is a " + std::to_string(a.ndim()) + "-dimensional array: give one value per row"});
      continue;
    }
    const char kind = a.dtype().kind();
    const auto size = static_cast<std::size_t>(a.size());
    if (kind == 'b') {
      c.is_bool = true;
      auto b = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(a);
      c.bools.assign(b.data(), b.data() + size);
    } else if (kind == 'f' || kind == 'i' || kind == 'u') {
      c.is_number = true;
      c.numbers = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    } else {
      c.text.reserve(size);
      for (py::ssize_t i = 0; i < a.size(); ++i) {
        std::string s = py::str(a.attr("__getitem__")(i)).cast<std::string>();
        if (s.find_first_of(",\n\r") != std::string::npos)
          problems.push_back({std::string(table_name) + ":" + std::to_string(i + 2), c.name,
                              "= '" + s + "' holds a comma or a line break: a batch field cannot"});
        c.text.push_back(std::move(s));
      }
    }
    if (c.name.find_first_of(",\n\r") != std::string::npos)
      problems.push_back({table_name, c.name, "holds a comma or a line break: a column name cannot"});
    if (n && *n != size)
      problems.push_back(
          {table_name, c.name, "has " + std::to_string(size) + " rows, the columns before it " + std::to_string(*n)});
    if (!n) n = size;
    cols.push_back(std::move(c));
  }
  if (!problems.empty()) throw ConfigError(std::move(problems));
  rows = n.value_or(0);
  return cols;
}

void append_field(std::string& out, const Column& c, std::size_t i) {
  if (c.is_bool) {
    out += c.bools[i] ? "true" : "false";
  } else if (c.is_number) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, c.numbers.data()[i]);
    out.append(buf, r.ptr);
  } else if (i < c.text.size()) {
    out += c.text[i];
  }
}

// A column of words (regime, model, status, ...): few distinct ones over many rows, so each
// row keeps the index of its word and each word is one Python str, shared by its rows in a
// numpy object array (fixed-width str arrays would hold the longest note for every row).
struct Words {
  std::map<std::string, std::uint32_t, std::less<>> index;
  std::vector<std::uint32_t> codes;
  void push(std::string_view w) {
    auto it = index.find(w);
    if (it == index.end()) it = index.emplace(std::string(w), static_cast<std::uint32_t>(index.size())).first;
    codes.push_back(it->second);
  }
  [[nodiscard]] py::array array() const {
    std::vector<py::str> strs(index.size());
    for (const auto& [w, k] : index) strs[k] = py::str(w);
    py::array a = py::module_::import("numpy").attr("empty")(codes.size(), "object");
    auto** out = static_cast<PyObject**>(a.mutable_data());
    for (std::size_t i = 0; i < codes.size(); ++i) {
      PyObject* o = strs[codes[i]].ptr();
      Py_INCREF(o);
      Py_XDECREF(out[i]);  // numpy filled it with None
      out[i] = o;
    }
    return a;
  }
};

bool numeric_output(const std::string& name) {
  return name != "regime" && name != "model" && name != "status" && name != "drag_constant_source" && name != "notes";
}

py::dict batch(const io::LoadedScene& loaded, const py::object& table_arg, int threads, const std::string& id_column) {
  const py::dict table = py::isinstance<py::dict>(table_arg) ? py::reinterpret_borrow<py::dict>(table_arg)
                                                             : py::dict(table_arg);  // a DataFrame, pairs: dict() of it
  if (threads < 0 || threads > 256)
    throw ConfigError("", "threads", "= " + std::to_string(threads) + " violates 0 <= threads <= 256");
  std::size_t n = 0;
  const auto cols = table_columns(table, n);
  const auto out_names = io::BatchEngine::output_columns();
  // Parsed outputs: numbers (NaN: empty) and text, by output column; the copied columns are
  // returned as given.
  std::vector<std::vector<double>> numbers(out_names.size());
  std::vector<Words> text(out_names.size());
  {
    py::gil_scoped_release release;
    std::string header;
    for (const auto& c : cols) header += (header.empty() ? "" : ",") + c.name;
    if (cols.empty() || header.empty())
      throw ConfigError(table_name, "",
                        "is empty: give a dict of columns, e.g. " + io::batch_column_names(loaded.scene).front() +
                            ", shaking.amplitude_m, each an array of one value per scene");
    if (n == 0) throw ConfigError(table_name, "", "has columns but no rows: give one value per scene in each column");
    io::BatchEngine engine(loaded, table_name, header, 1, id_column);
    const int used = threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    for (auto& v : numbers) v.reserve(n);
    constexpr std::size_t chunk = 65536;  // as run_batch: bounds the text held at once
    std::string rows_text, out;
    std::vector<io::BatchEngine::Row> rows;
    for (std::size_t first = 0; first < n; first += chunk) {
      const std::size_t last = std::min(n, first + chunk);
      rows_text.clear();
      rows.clear();
      for (std::size_t i = first; i < last; ++i) {
        const std::size_t begin = rows_text.size();
        for (std::size_t j = 0; j < cols.size(); ++j) {
          if (j) rows_text += ',';
          append_field(rows_text, cols[j], i);
        }
        rows.push_back({static_cast<long>(i + 2), begin, rows_text.size() - begin});
        rows_text += '\n';
      }
      out.clear();
      engine.run_chunk(rows_text, rows, used, out);
      // One output line per row, in order; its first fields are the output columns (notes
      // hold no comma), the copied ones follow.
      std::size_t pos = 0;
      while (pos < out.size()) {
        const std::size_t end = out.find('\n', pos);
        const std::string_view line(out.data() + pos, (end == std::string::npos ? out.size() : end) - pos);
        std::size_t start = 0;
        for (std::size_t k = 0; k < out_names.size(); ++k) {
          const std::size_t comma = line.find(',', start);
          const std::string_view f =
              line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
          if (numeric_output(out_names[k])) {
            double x = std::numeric_limits<double>::quiet_NaN();
            if (!f.empty()) std::from_chars(f.data(), f.data() + f.size(), x);
            numbers[k].push_back(x);
          } else {
            text[k].push(f);
          }
          start = comma == std::string_view::npos ? line.size() : comma + 1;
        }
        pos = end == std::string::npos ? out.size() : end + 1;
      }
    }
  }
  py::dict d;
  auto np = py::module_::import("numpy");
  for (std::size_t k = 0; k < out_names.size(); ++k) {
    if (out_names[k] == "line") {
      // The row's index in the table (the CSV's line less 2).
      py::array_t<long long> row(static_cast<py::ssize_t>(n));
      for (std::size_t i = 0; i < n; ++i) row.mutable_data()[i] = static_cast<long long>(numbers[k][i]) - 2;
      d["row"] = row;
    } else if (numeric_output(out_names[k])) {
      d[py::str(out_names[k])] = array(numbers[k]);
    } else {
      d[py::str(out_names[k])] = text[k].array();
    }
  }
  // The columns that name no scene key, copied as they were given.
  const auto tables = io::key_tables();
  for (const auto& [k, v] : table) {
    const auto name = py::str(k).cast<std::string>();
    const auto dot = name.find('.');
    const std::string t = dot == std::string::npos ? "" : name.substr(0, dot);
    const bool scene_table = std::find(tables.begin(), tables.end(), t) != tables.end();
    if (!scene_table || name == id_column) d[py::str(name)] = np.attr("asarray")(v);
  }
  return d;
}

// ---- analyze -------------------------------------------------------------------------------
// The keys of `liquefy analyze --json` (its runs and summary), with each run's t, h and chi.
bool has_fit(const analysis::RunAnalysis& a) {
  return a.half_life.ok() || (a.half_life.status == analysis::HalfLifeStatus::not_straight && a.half_life.points > 0);
}

py::dict analyze(const py::object& paths_arg, bool experiment, bool h_inf_from_final, bool allow_unrested,
                 const py::object& progress_fn) {
  const auto given = path_list(paths_arg);
  Progress progress(progress_fn);
  analysis::AnalysisOptions options;
  if (experiment) options.criteria = analysis::regime_criteria(analysis::DataKind::experiment);
  options.h_inf_from_final = h_inf_from_final;
  std::vector<analysis::Trajectory> trajectories;
  std::vector<analysis::RunAnalysis> runs;
  without_gil(progress, [&] {
    const auto paths = io::expand_run_paths(given);
    auto analyzed = io::analyze_run_files(paths, options, allow_unrested, [&](std::size_t i) {
      progress("analyze " + paths[i], static_cast<double>(i) / static_cast<double>(paths.size()));
    });
    runs = std::move(analyzed.runs);
    trajectories = std::move(analyzed.trajectories);
    progress("analyze", 1.0);
    return 0;
  });
  py::list out_runs;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& a = runs[i];
    const auto& c = a.conditions;
    const bool fit = has_fit(a);
    const auto when = [&](bool b, double x) { return b ? opt(x) : py::object(py::none()); };
    py::dict r;
    r["file"] = a.source;
    r["saturated"] = c.saturated;
    r["gamma"] = c.gamma;
    r["f_Hz"] = c.frequency;
    r["pgv_m_s"] = c.pgv;
    r["regime"] = a.cls.label();
    r["chi_final"] = a.chi_final;
    r["chi_drop"] = a.cls.chi_drop;
    r["accel_sd_m_s2"] = a.cls.accel_sd;
    r["accel_sd_from"] = std::string(a.cls.accel_from_run ? "run" : "csv_rows");
    r["t_half_s"] = when(a.half_life.ok(), a.half_life.t_half);
    r["t_half_pgv_m"] = opt(a.t_half_pgv);
    r["h_inf_m"] = when(fit, a.half_life.h_inf);
    r["r"] = when(fit, a.half_life.r);
    r["window_start_s"] = when(fit, a.half_life.window_start);
    r["window_end_s"] = when(fit, a.half_life.window_end);
    r["law"] = std::string(analysis::sinking_law_names.name(a.law));
    r["r2_exp"] = when(a.laws.fitted, a.laws.r2_exp);
    r["r2_log"] = when(a.laws.fitted, a.laws.r2_log);
    r["half_life_status"] = std::string(analysis::half_life_status_names.name(a.half_life.status));
    r["half_life_why"] = a.half_life.why;
    r["t"] = array(trajectories[i].t);
    r["h"] = array(trajectories[i].h);
    r["chi"] = array(trajectories[i].chi);
    out_runs.append(r);
  }
  const auto sum = analysis::summarize_runs(runs, trajectories);
  const auto& sp = sum.t_half_pgv;
  const auto when = [&](double x) { return sp.count ? opt(x) : py::object(py::none()); };
  py::dict s;
  s["runs"] = static_cast<long>(runs.size());
  s["rigid"] = sum.rigid;
  s["hl"] = sum.hl;
  s["gel"] = sum.gel;
  s["dry"] = sum.dry;
  s["too_short"] = sum.too_short;
  s["chi_drop_threshold"] = options.criteria.chi_drop;
  s["t_half_pgv_count"] = sp.count;
  s["t_half_pgv_median_m"] = when(sp.median);
  s["t_half_pgv_q1_m"] = when(sp.q1);
  s["t_half_pgv_q3_m"] = when(sp.q3);
  s["t_half_pgv_min_m"] = when(sp.min);
  s["t_half_pgv_max_m"] = when(sp.max);
  const auto b = [&](double x) { return sum.has_t_50_pgv() && std::isfinite(x) ? opt(x) : py::object(py::none()); };
  s["t_50_pgv_exponent"] = b(sum.t_50_pgv.exponent);
  s["t_50_pgv_exponent_ci_lo"] = b(sum.t_50_pgv.ci.lo);
  s["t_50_pgv_exponent_ci_hi"] = b(sum.t_50_pgv.ci.hi);
  s["t_50_pgv_points"] = sum.t_50_pgv.groups;
  s["t_50_pgv_runs"] = sum.t_50_pgv.samples;
  py::dict d;
  d["runs"] = out_runs;
  d["summary"] = s;
  return d;
}

// ---- fit -----------------------------------------------------------------------------------
struct FitArgs {
  std::optional<std::string> scene, out;
  io::FitRequest request;  // the fit's own options (model, starts, ranges, tolerances, initial)
  std::map<std::string, double> half_lives;
  bool compare = true, allow_unrested = false;
};

// `liquefy fit`'s options from the keyword arguments, through the one translation the CLI
// shares; problems are keyed by the keyword (the CLI reports them against its flag).
fit::FitOptions fit_options(const FitArgs& a) {
  std::vector<ConfigProblem> problems;
  auto f = io::fit_options(
      a.request, [](std::string_view field) { return std::string(field); }, problems);
  for (const auto& [file, s] : a.half_lives)
    if (!(s > 0.0) || !std::isfinite(s))
      problems.push_back({"", "half_lives", "['" + file + "'] = " + fmt(s) + " violates seconds > 0"});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  return f;
}

py::dict fit_call(const py::object& paths_arg, const FitArgs& a, const py::object& progress_fn) {
  const auto given = path_list(paths_arg);
  Progress progress(progress_fn);
  auto options = fit_options(a);
  io::ReferenceRuns set;
  fit::FitResult result;
  std::vector<fit::ModelScore> scores;
  without_gil(progress, [&] {
    const auto files = io::expand_fit_paths(given);
    if (a.out) io::check_writable(*a.out);
    io::ReferenceRunsOptions ro;
    if (a.scene) ro.scene = *a.scene;
    for (const auto& [file, s] : a.half_lives)
      ro.half_lives[std::filesystem::path(file).lexically_normal().string()] = s;
    ro.allow_unrested = a.allow_unrested;
    ro.half_life_about_final_depth = a.request.depth_factor_per_run;
    set = io::load_reference_runs(files, ro);
    // fraction: the share of the fit's stages begun (the fit, the leave-one-out's profile of C
    // where it has one, each leave-one-out refit, the comparison's six fits, less the one it
    // takes from the fit under Levenberg–Marquardt); the stage names say which.
    const double stages =
        1.0 + (a.request.leave_one_out && set.runs.size() > 1 ? static_cast<double>(set.runs.size()) + 1.0 : 0.0) +
        (a.compare ? (options.method == fit::FitMethod::lm ? 5.0 : 6.0) : 0.0);
    std::string last;
    double begun = 0.0;
    if (progress.enabled())
      options.progress = [&](const fit::FitProgress& p) {
        if (p.stage != last) last = p.stage, ++begun;
        progress(p.stage + ": " + std::to_string(p.evaluations) + " evaluations, best rms misfit " + fmt(p.rms(), 4),
                 (begun - 1.0) / stages);
      };
    result = fit::fit_drag(set.runs, options);
    if (a.compare) scores = fit::compare_models(set.runs, options, &result);
    if (a.out) io::write_calibration(*a.out, io::calibration_from_fit(result, set.files, io::utc_now()));
    progress("done", 1.0);
    return 0;
  });
  // The keys of `liquefy fit --json`.
  py::dict j;
  auto se = [&](fit::Parameter p) {
    const auto* e = result.estimate(p);
    return opt(e ? e->se : std::nullopt);
  };
  j["scene"] = set.scene.source;
  j["model"] = std::string(sinking::model_names.name(result.model));
  j["optimizer"] = std::string(fit::fit_method_names.name(result.method));
  j["algorithm"] = result.optimizer.algorithm;
  j["status"] = std::string(fit::optimize_status_names.name(result.optimizer.status));
  j["quality"] = std::string(result.quality());
  j["weak_reasons"] = result.weak_reasons;
  j["code"] = result.optimizer.code;
  j["evaluations"] = static_cast<long>(result.optimizer.evaluations);
  j["constant"] = result.drag.constant;
  j["constant_se"] = se(fit::Parameter::constant);
  j["pgv_exponent"] = result.drag.pgv_exponent;
  j["pgv_exponent_se"] = se(fit::Parameter::pgv_exponent);
  j["pgv_reference"] = result.drag.pgv_reference;
  j["final_depth_factor"] = result.drag.final_depth_factor;
  j["final_depth_factor_se"] = se(fit::Parameter::final_depth_factor);
  j["depth_factor_per_run"] = result.depth_factor_per_run;
  j["record_law"] = result.record_law;  // "" when no run was record-driven
  j["record_runs"] = static_cast<long>(result.record_runs);
  if (result.depth_factor_per_run) {
    std::vector<std::optional<double>> f, f_se;
    for (const auto& r : result.runs) f.emplace_back(r.final_depth_factor), f_se.push_back(r.final_depth_factor_se);
    j["run_final_depth_factor"] = opt_list(f);
    j["run_final_depth_factor_se"] = opt_list(f_se);
  }
  py::list run_rms, fits;
  for (const auto& r : result.runs) {
    run_rms.append(r.rms_misfit);
    py::dict f;
    f["name"] = r.name;
    f["pgv"] = r.pgv;
    f["points"] = r.points;
    f["rms_misfit"] = r.rms_misfit;
    f["final_depth_factor"] = r.final_depth_factor;
    f["t"] = array(r.t);
    f["chi"] = array(r.chi);
    f["chi_model"] = array(r.chi_model);
    fits.append(f);
  }
  j["run_rms_misfit"] = run_rms;
  j["rms_misfit"] = result.rms_misfit;
  j["rss"] = result.rss;
  j["points"] = result.points;
  j["aic"] = result.aic;
  j["median_thalf_pgv"] = opt(result.median_thalf_pgv);
  j["thalf_pgv_count"] = result.thalf_pgv_count;
  j["runs"] = set.files;
  j["skipped"] = set.skipped;
  for (const auto& s : scores) {
    const std::string k = fit::score_key(s);
    if (s.error.empty()) {
      j[py::str("aic_" + k)] = s.aic;
      j[py::str("rms_misfit_" + k)] = s.rms_misfit;
      j[py::str("constant_" + k)] = s.constant;
      j[py::str("evaluations_" + k)] = static_cast<long>(s.evaluations);
    } else {
      j[py::str("aic_" + k)] = py::none();
    }
  }
  j["notes"] = result.notes;
  py::list loo;
  for (const auto& l : result.leave_one_out) {
    py::dict d;
    d["held_out"] = l.held_out;
    d["constant"] = l.constant;
    d["held_out_rms"] = l.held_out_rms;
    d["held_out_factor"] = opt(l.held_out_factor);
    d["status"] = std::string(fit::optimize_status_names.name(l.status));
    d["evaluations"] = l.evaluations;
    loo.append(d);
  }
  j["leave_one_out"] = loo;
  // How the refits were made: one profile of C at this many values (0: a full refit per run).
  j["leave_one_out_profile_points"] = result.leave_one_out_profile_points;
  j["run_fits"] = fits;  // per run: t, chi (the data) and chi_model (the fitted model), for charts
  j["summary"] = result.summary();
  return j;
}

// ---- dem -----------------------------------------------------------------------------------
py::dict dem_call(const io::LoadedScene& loaded, const std::optional<double>& amplitude,
                  const std::optional<double>& gamma, const std::optional<double>& frequency,
                  const std::optional<double>& duration, int threads, const std::optional<std::string>& bed_cache,
                  bool allow_unrested, const py::object& progress_fn) {
  if (!loaded.dem)
    throw ConfigError(loaded.source, "dem", "table is missing: the DEM needs [dem] (see models/paper_dem.toml)");
  const dem::DemScene& scene = *loaded.dem;
  // The shaking, as `liquefy dem`'s: the arguments override the scene's [shaking].
  std::vector<ConfigProblem> problems;
  const dem::ShakeSpec shake = io::dem_shaking(loaded, {amplitude, gamma, frequency, duration}, "", problems);
  if (threads < 0 || threads > 256)
    problems.push_back({"", "threads", "= " + std::to_string(threads) + " violates 0 <= threads <= 256"});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  const int used = threads > 0          ? threads
                   : scene.count < 1000 ? 1
                                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  Progress progress(progress_fn);
  std::optional<dem::DemRun> run;
  std::optional<dem::Instability> failure;
  analysis::RunClass cls;
  without_gil(progress, [&] {
    // Stages, as fractions of the call: packing (or the cached bed) and settling the first 20 %,
    // shaking the rest (its simulated time).
    const dem::Progress before = [&](const std::string& stage, double, double frac) { progress(stage, 0.1 * frac); };
    const std::string cache = io::bed_cache_path(bed_cache ? *bed_cache : io::default_cache_dir(), scene);
    std::optional<dem::Bed> bed = io::load_cached_bed(cache);
    if (!bed) {
      bed = dem::pack_bed(scene, used, before);
      io::save_cached_bed(cache, *bed);
    }
    run.emplace(scene, *bed, shake, used,
                [&](const std::string& stage, double, double frac) { progress(stage, 0.1 + 0.1 * frac); });
    if (const auto& rest = run->rest(); !rest.rested && !allow_unrested)
      throw NumericalError("dem", "settle intruder", "not at rest", run->engine().time(),
                           rest.str() + ", with dem.settle_time = " + fmt(scene.settle_time) +
                               " s and dem.rest_energy = " + fmt(scene.rest_energy) +
                               ": give it longer with overrides {'dem.settle_time': SECONDS}, or "
                               "pass allow_unrested=True to shake it anyway");
    // The chunks of `liquefy dem` without VTK frames: the same steps, so the same rows.
    const double chunk = std::min(0.05, std::max(0.001, shake.duration / 200.0));
    while (!run->done() && !failure) {
      failure = run->advance(chunk);
      progress("shaking", 0.2 + 0.8 * run->shake_time() / shake.duration);
    }
    // The classification `liquefy dem` and analyze make (analysis::classify_trajectory): chi
    // from the rows, the acceleration s.d. from the run's own statistic, too_short from the
    // shaking recorded against one period.
    const auto s = run->summary();
    analysis::Trajectory record;
    for (const auto& r : run->rows()) record.t.push_back(r.t), record.chi.push_back(r.chi), record.ay.push_back(r.ay);
    record.header.frequency = shake.frequency;
    record.header.duration = shake.duration;
    record.header.accel = analysis::RunAccel{
        s.accel.sd, s.accel.sample_interval, s.accel.window, s.accel.accelerations, s.accel.windows, s.accel.sds};
    if (failure) record.header.stopped_early = failure->str();
    cls = analysis::classify_trajectory(record);
    return 0;
  });
  if (failure) throw NumericalError("dem", "advance", "unstable", failure->t, failure->str());
  const auto s = run->summary();
  py::dict j;  // the keys of `liquefy dem --json` but its timings, and the rows
  j["scene"] = loaded.source;
  j["regime"] = cls.label();
  j["chi_final"] = s.chi_final;
  j["chi_drop"] = cls.chi_drop;
  j["h_final_over_iso"] = opt(s.h_final_over_iso);
  j["accel_sd"] = cls.accel_sd;
  j["accel_sample_s"] = s.accel.sample_interval;
  j["accel_window_s"] = s.accel.window;
  j["accel_windows_s"] = s.accel.windows;
  j["accel_sd_by_window"] = s.accel.sds;
  j["porosity"] = s.porosity;
  j["water_level"] = s.water_level;
  j["h0"] = s.h0;
  j["h_final"] = s.h_final;
  j["h0_level"] = s.h0_level;
  j["h_final_level"] = s.h_final_level;
  j["h_iso"] = opt(s.h_iso);
  j["gamma"] = s.gamma;
  j["pgv"] = s.pgv;
  j["amplitude"] = shake.amplitude;
  j["frequency"] = shake.frequency;
  j["duration"] = shake.duration;
  if (loaded.record) {  // the walls followed a record: which, as `liquefy dem --json` says
    const auto m = io::run_motion(*loaded.record);
    j["motion_file"] = m.file;
    j["motion_fnv1a64"] = "0x" + hex16(m.fnv1a64);
    j["motion_factor"] = m.factor;
    j["motion_window"] = m.window;
    j["motion_arias_m_s"] = m.arias;
    j["motion_d5_95_s"] = m.d5_95;
  }
  j["dt"] = s.dt;
  j["particle_steps"] = s.particle_steps;
  j["threads"] = used;
  j["rested"] = s.rest.rested;
  j["rest_intruder_ke_J"] = s.rest.intruder_ke;
  j["rest_intruder_threshold_J"] = s.rest.intruder_threshold;
  j["notes"] = s.notes;
  // The trajectory CSV's columns (io/dem_output.hpp), SI units.
  const auto& rows = run->rows();
  auto column = [&](double dem::DemRow::*field) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (const auto& r : rows) v.push_back(r.*field);
    return array(v);
  };
  j["t"] = column(&dem::DemRow::t);
  j["x"] = column(&dem::DemRow::x);
  j["y"] = column(&dem::DemRow::y);
  j["h"] = column(&dem::DemRow::h);
  j["chi"] = column(&dem::DemRow::chi);
  j["vx"] = column(&dem::DemRow::vx);
  j["vy"] = column(&dem::DemRow::vy);
  j["ax"] = column(&dem::DemRow::ax);
  j["ay"] = column(&dem::DemRow::ay);
  j["box_x"] = column(&dem::DemRow::box_x);
  j["h_level"] = column(&dem::DemRow::h_level);
  return j;
}

}  // namespace

PYBIND11_MODULE(liquefy, m) {
  gsl_set_error_handler_off();  // GSL return codes are checked; never abort() the interpreter
  m.doc() = "liquefy: drained soil liquefaction under earthquake shaking (SI units)";
  m.attr("__version__") = LIQUEFY_VERSION;

  static py::exception<Error> error(m, "Error");
  static py::exception<ConfigError> config_error(m, "ConfigError", error.ptr());
  static py::exception<NumericalError> numerical_error(m, "NumericalError", error.ptr());
  static py::exception<IoError> io_error(m, "IoError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      py::list problems;
      for (const auto& q : e.problems()) {
        py::dict d;
        d["where"] = q.where;
        d["key"] = q.key;
        d["message"] = q.message;
        problems.append(d);
      }
      py::object exc = py::reinterpret_borrow<py::object>(config_error.ptr())(e.what());
      exc.attr("problems") = problems;
      PyErr_SetObject(config_error.ptr(), exc.ptr());
    } catch (const NumericalError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(numerical_error.ptr())(e.what());
      exc.attr("t_reached") =
          std::isnan(e.t_reached()) ? py::object(py::none()) : py::object(py::float_(e.t_reached()));
      PyErr_SetObject(numerical_error.ptr(), exc.ptr());
    } catch (const IoError& e) {
      io_error(e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });

  py::class_<io::LoadedScene>(m, "Scene", "A validated scene (load_scene)")
      .def_readonly("source", &io::LoadedScene::source)
      .def_readonly("warnings", &io::LoadedScene::warnings)
      .def_property_readonly("has_shaking", [](const io::LoadedScene& s) { return s.scene.shaking.has_value(); })
      .def("__repr__", [](const io::LoadedScene& s) { return "<liquefy.Scene " + s.source + ">"; });

  m.def(
      "load_scene",
      [](const py::object& path, const py::dict& overrides, const py::object& motion) {
        const auto os = py::module_::import("os");
        io::SceneSources sources;
        sources.overrides = override_strings(overrides);
        // A record replacing [shaking], as `--motion FILE`: from the working directory (made
        // absolute here, so that it does not depend on how the scene's path was given).
        if (!motion.is_none())
          sources.motion = py::str(os.attr("path").attr("abspath")(os.attr("fspath")(motion))).cast<std::string>();
        sources.motion_flag = "motion=";
        if (py::isinstance<py::dict>(path)) {
          const auto text = toml_from_dict(path.cast<py::dict>());
          py::gil_scoped_release release;
          return io::parse_scene(text, "<dict>", sources);
        }
        const auto file = py::str(os.attr("fspath")(path)).cast<std::string>();
        py::gil_scoped_release release;
        return io::load_scene(file, sources);
      },
      py::arg("path"), py::arg("overrides") = py::dict(), py::arg("motion") = py::none(),
      "A scene from a TOML file (str or PathLike), or from a dict of its tables "
      "({'medium': {...}, 'intruder': {...}, ...}); overrides {'table.key': value} are checked "
      "exactly like the file (liquefy --set). motion: a ground-motion record (AT2, CSV, two-column; "
      "str or PathLike) replacing the scene's [shaking], as `--motion FILE` (scale or cut it with "
      "overrides {'shaking.target_pga': G, 'shaking.window': 'd5-95', ...}); thresholds, sink and dem "
      "then take the record. Raises ConfigError or IoError.");

  m.def("thresholds", &thresholds, py::arg("scene"),
        "rho_eff and the regime boundaries as a dict (the keys of `liquefy thresholds --json`)");

  py::class_<Result>(m, "SinkResult", "The sinking report (the keys of `liquefy sink --json`)")
      .def_property_readonly("regime",
                             [](const Result& r) { return std::string(physics::regime_names.name(r.regime)); })
      .def_readonly("gamma", &sinking::SinkReport::gamma)
      .def_readonly("pga", &sinking::SinkReport::pga)
      .def_readonly("pgv", &sinking::SinkReport::pgv)
      .def_property_readonly("rho_eff", [](const Result& r) { return r.thresholds.rho_eff; })
      .def_property_readonly("gamma_hl", [](const Result& r) { return r.thresholds.gamma_hl; })
      .def_property_readonly("gamma_gel_immersed", [](const Result& r) { return r.thresholds.gamma_gel_immersed; })
      .def_readonly("h0", &sinking::SinkReport::h0)
      .def_property_readonly("h_eq", [](const Result& r) { return opt(r.h_eq); })
      .def_property_readonly("t_half", [](const Result& r) { return opt(r.t_half); })
      .def_readonly("h_final", &sinking::SinkReport::h_final)
      .def_readonly("settlement", &sinking::SinkReport::settlement)
      .def_readonly("t_end", &sinking::SinkReport::t_end)
      .def_property_readonly("model",
                             [](const Result& r) {
                               return std::string(r.choice.model ? sinking::model_names.name(*r.choice.model) : "none");
                             })
      .def_property_readonly("integrator", [](const Result& r) { return r.choice.integrator; })
      .def_property_readonly("reason", [](const Result& r) { return r.choice.reason; })
      .def_readonly("sinks_through", &sinking::SinkReport::sinks_through)
      .def_property_readonly("status",
                             [](const Result& r) { return std::string(sinking::status_names.name(r.result.status)); })
      .def_readonly("stop_reason", &sinking::SinkReport::stop_reason)
      .def_property_readonly("t_settled", [](const Result& r) { return opt(r.result.t_settled); })
      .def_property_readonly("t_full_immersion", [](const Result& r) { return opt(r.result.t_full_immersion); })
      .def_property_readonly("t_bottom", [](const Result& r) { return opt(r.result.t_bottom); })
      .def_readonly("drag_t_half", &sinking::SinkReport::drag_t_half)
      .def_readonly("alpha", &sinking::SinkReport::alpha)
      .def_readonly("beta", &sinking::SinkReport::beta)
      .def_readonly("inertial_time", &sinking::SinkReport::inertial_time)
      .def_property_readonly("steps", [](const Result& r) { return r.result.stats.steps; })
      .def_property_readonly("rhs_evals", [](const Result& r) { return r.result.stats.rhs_evals; })
      .def_property_readonly("jac_evals", [](const Result& r) { return r.result.stats.jac_evals; })
      .def_readonly("notes", &sinking::SinkReport::notes)
      .def_property_readonly("tolerance", [](const Result& r) { return r.choice.tolerance; })
      .def_property_readonly("error_bound", [](const Result& r) { return opt(r.choice.bound); })
      .def_property_readonly("rung",
                             [](const Result& r) {
                               return std::string(r.choice.rung ? sinking::rung_names.name(*r.choice.rung) : "none");
                             })
      .def_property_readonly(
          "t", [](const Result& r) { return array(r.result.t); }, "s, output times")
      .def_property_readonly(
          "h", [](const Result& r) { return array(r.result.h); }, "m, immersed depth")
      .def_property_readonly(
          "v", [](const Result& r) { return array(r.result.v); }, "m/s, dh/dt")
      .def_property_readonly(
          "chi", [](const Result& r) { return array(r.chi); }, "1, normalized emerged volume")
      .def("summary", &sinking::SinkReport::summary, "the human-readable report")
      .def(
          "write_csv",
          [](const Result& r, const py::object& path) {
            const auto file = py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
            py::gil_scoped_release release;
            io::write_trajectory_csv(file, r, r.source);
          },
          py::arg("path"), "the trajectory CSV of `liquefy sink --out` (atomically; raises IoError)")
      .def("__repr__", [](const Result& r) { return "<liquefy.SinkResult " + r.brief() + ">"; });

  m.def("sink", &sink, py::arg("scene"), py::kw_only(), py::arg("model") = py::none(),
        py::arg("integrator") = py::none(), py::arg("tolerance") = py::none(),
        "The intruder's sinking (liquefy sink): model auto|inertial|overdamped|linear, an integrator "
        "name, --model auto's tolerance. Raises ConfigError or NumericalError.");
  m.def(
      "batch_columns", [](const io::LoadedScene& s) { return io::batch_column_names(s.scene); }, py::arg("scene"),
      "The column names batch() (and `sink --batch`) accepts for this scene, table.key with its SI unit");

  m.def(
      "batch", &batch, py::arg("scene"), py::arg("table"), py::kw_only(), py::arg("threads") = 0,
      py::arg("id_column") = "",
      "The scene evaluated once per row of `table`, a dict (or what dict() takes: a pandas DataFrame) of "
      "equal-length columns named as the CSV of "
      "`liquefy sink --batch` names them (batch_columns(scene); other names are copied through). Returns a dict of "
      "numpy arrays: row (the table's row index), the numbers of the results CSV (NaN where it is empty) and its "
      "words (regime, model, status, drag_constant_source, notes: object arrays of str), then the copied columns. threads: 0 = all "
      "cores. The batch engine of the CLI, GIL released. Bad rows raise ConfigError naming '<table>:N', N = row "
      "+ 2 (the row's line in the same table as a CSV), as the CLI does for the file.");

  m.def("analyze", &analyze, py::arg("paths"), py::kw_only(), py::arg("experiment") = false,
        py::arg("h_inf_from_final") = false, py::arg("allow_unrested") = false, py::arg("progress") = py::none(),
        "`liquefy analyze`: paths (a path, or a list of trajectory CSVs and directories of them) -> {'runs': [one "
        "dict per run, the keys of analyze --json, plus numpy t, h, chi], 'summary': {...}}. progress(stage, "
        "fraction) is called per file; an exception it raises stops the call and propagates.");

  m.def(
      "fit",
      [](const py::object& paths, std::optional<std::string> scene, std::string model, std::string optimizer,
         std::string algorithm, bool fit_exponent, bool fit_depth_factor, bool depth_factor_per_run,
         std::optional<double> constant, std::optional<double> exponent, std::optional<double> factor,
         std::optional<std::pair<double, double>> constant_range,
         std::optional<std::pair<double, double>> exponent_range, std::optional<std::pair<double, double>> factor_range,
         int max_evaluations, double xtol, double ftol, const py::dict& half_lives, bool leave_one_out, bool compare,
         bool compare_from_start, bool allow_unrested, const py::object& initial, const py::object& out,
         const py::object& progress, std::string record_law, int threads) {
        FitArgs a;
        auto fspath = py::module_::import("os").attr("fspath");
        a.scene = scene;
        auto& q = a.request;
        q.model = model, q.optimizer = optimizer, q.algorithm = algorithm;
        q.fit_exponent = fit_exponent, q.fit_depth_factor = fit_depth_factor;
        q.depth_factor_per_run = depth_factor_per_run;
        q.constant = constant, q.exponent = exponent, q.factor = factor;
        q.constant_range = constant_range, q.exponent_range = exponent_range, q.factor_range = factor_range;
        q.max_evaluations = max_evaluations, q.x_rel_tol = xtol, q.f_rel_tol = ftol;
        for (const auto& [k, v] : half_lives) a.half_lives[py::str(fspath(k)).cast<std::string>()] = v.cast<double>();
        q.leave_one_out = leave_one_out, a.compare = compare, q.compare_from_start = compare_from_start;
        a.allow_unrested = allow_unrested;
        q.record_law = record_law;
        q.threads = threads;
        if (!initial.is_none()) q.initial = py::str(fspath(initial)).cast<std::string>();
        if (!out.is_none()) a.out = py::str(fspath(out)).cast<std::string>();
        return fit_call(paths, a, progress);
      },
      py::arg("paths"), py::kw_only(), py::arg("scene") = py::none(), py::arg("model") = "inertial",
      py::arg("optimizer") = "lm", py::arg("algorithm") = "LN_BOBYQA", py::arg("fit_exponent") = false,
      py::arg("fit_depth_factor") = false, py::arg("depth_factor_per_run") = false, py::arg("constant") = py::none(),
      py::arg("exponent") = py::none(), py::arg("factor") = py::none(), py::arg("constant_range") = py::none(),
      py::arg("exponent_range") = py::none(), py::arg("factor_range") = py::none(), py::arg("max_evaluations") = 5000,
      py::arg("xtol") = 1e-8, py::arg("ftol") = 1e-12, py::arg("half_lives") = py::dict(),
      py::arg("leave_one_out") = true, py::arg("compare") = true, py::arg("compare_from_start") = false,
      py::arg("allow_unrested") = false, py::arg("initial") = py::none(), py::arg("out") = py::none(),
      py::arg("progress") = py::none(), py::arg("record_law") = std::string(motion::default_record_law),
      py::arg("threads") = 0,
      "`liquefy fit`: the drag law calibrated against the H.L. runs among paths. The keyword arguments are its "
      "flags (--no-leave-one-out: leave_one_out=False, --no-compare: compare=False, --half-life F=S: half_lives={F: S}, "
      "ranges as (lo, hi) tuples, out: the calibration TOML). Returns the keys of fit --json, plus leave_one_out "
      "(and leave_one_out_profile_points: the profile of C the refits came from, 0 for a refit per run), "
      "summary (the report) and run_fits (per run: name, pgv, t, chi and chi_model as numpy arrays). "
      "progress(stage, fraction): fraction is the share of the stages begun (the fit, each leave-one-out refit, the "
      "six comparison fits).");

  m.def("dem", &dem_call, py::arg("scene"), py::kw_only(), py::arg("amplitude") = py::none(),
        py::arg("gamma") = py::none(), py::arg("frequency") = py::none(), py::arg("duration") = py::none(),
        py::arg("threads") = 0, py::arg("bed_cache") = py::none(), py::arg("allow_unrested") = false,
        py::arg("progress") = py::none(),
        "`liquefy dem` for small runs: a scene with a [dem] table, the shaking from the arguments or [shaking]. "
        "The bed comes from the cache (bed_cache, default $LIQUEFY_CACHE or ~/.cache/liquefy) or is packed and "
        "cached. Returns the keys of dem --json (but its timings) and the trajectory columns t, x, y, h, chi, vx, vy, "
        "ax, ay, box_x, h_level as numpy arrays (SI). progress(stage, fraction) as the run goes.");
}
