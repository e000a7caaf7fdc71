#include "liquefy/io/calibration.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "toml_reader.hpp"

namespace liquefy::io {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// The calibration's getters on the shared core (toml_reader.hpp), keys named prefix + key
// ("drag.", "runs[0]."), with the messages this format has always given.
class CalReader : public TomlReader {
 public:
  explicit CalReader(std::string file) : TomlReader(std::move(file), {}, false) {}

  void problem(const toml::node* n, const std::string& key, const std::string& message) {
    TomlReader::problem(n, key, message);
  }
  void allow_only(const toml::table& t, const std::string& prefix, const std::set<std::string>& keys) {
    TomlReader::allow_only(t, prefix, keys, "key");
  }
  // A number in (lo, hi] (or [lo, hi] with lo_closed).
  std::optional<double> number(const toml::table& t, const std::string& prefix, const std::string& key, double lo,
                               double hi, bool lo_closed, bool required, const std::string& unit) {
    const std::string range = fmt(lo) + (lo_closed ? " <= " : " < ") + key + (hi < inf ? " <= " + fmt(hi) : "");
    return TomlReader::number(&t, prefix + key, key, Range{lo, hi, !lo_closed, false}, range, required, unit);
  }
  std::optional<std::string> text(const toml::table& t, const std::string& prefix, const std::string& key,
                                  bool required) {
    return TomlReader::string(&t, prefix + key, key, required, "a string");
  }
  std::optional<long> integer(const toml::table& t, const std::string& prefix, const std::string& key) {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    auto i = n->as_integer();
    if (!i || i->get() < 0) {
      problem(n, prefix + key, "must be an integer >= 0");
      return std::nullopt;
    }
    return static_cast<long>(i->get());
  }
  // A string that must be one of `choices` ("a | b").
  template <class Names>
  std::optional<std::string> choice(const toml::table& t, const std::string& prefix, const std::string& key,
                                    const Names& names, bool required) {
    auto s = text(t, prefix, key, required);
    if (s && !names.parse(*s)) {
      problem(t.get(key), prefix + key, "= '" + *s + "' is not one of " + names.choices());
      return std::nullopt;
    }
    return s;
  }
};

bool is_hash(const std::string& s) {
  if (s.size() != 18 || s.rfind("0x", 0) != 0) return false;
  for (std::size_t i = 2; i < s.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

// A TOML string literal for a file name or message (basic string, escaped).
std::string quoted(const std::string& s) {
  std::ostringstream o;
  o << toml::value<std::string>(s);
  return o.str();
}

}  // namespace

std::string fnv1a64_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot be read (to hash it)");
  Fnv1a h;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    h.bytes(buf, static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  char out[24];
  std::snprintf(out, sizeof out, "0x%016llx", static_cast<unsigned long long>(h.digest()));
  return out;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Calibration calibration_from_fit(const fit::FitResult& f, const std::vector<std::string>& files,
                                 const std::string& date, const fit::SeedBootstrap* bootstrap) {
  Calibration c;
  c.drag.law = physics::drag_laws()[0].name;  // the fit calibrates the pgv law
  c.drag.constant = f.drag.constant;
  c.drag.pgv_exponent = f.drag.pgv_exponent;
  c.drag.pgv_reference = f.drag.pgv_reference;
  c.final_depth_factor = f.drag.final_depth_factor;
  auto se = [&](fit::Parameter p) {
    const auto* e = f.estimate(p);
    return e ? e->se : std::nullopt;
  };
  c.constant_se = se(fit::Parameter::constant);
  if (bootstrap && bootstrap->resamples > 0) {
    c.constant_interval = std::pair{bootstrap->interval.lo, bootstrap->interval.hi};
    c.constant_interval_resamples = bootstrap->resamples;
  }
  c.pgv_exponent_se = se(fit::Parameter::pgv_exponent);
  c.final_depth_factor_se = se(fit::Parameter::final_depth_factor);
  c.model = sinking::model_names.name(f.model);
  c.algorithm = f.optimizer.algorithm;
  c.status = fit::optimize_status_names.name(f.optimizer.status);
  c.evaluations = f.optimizer.evaluations;
  c.points = f.points;
  c.rms_misfit = f.rms_misfit;
  c.aic = f.aic;
  c.quality = f.quality();
  c.weak_reasons = f.weak_reasons;
  c.program_version = LIQUEFY_VERSION;
  c.date = date;
  for (std::size_t i = 0; i < f.runs.size(); ++i) {
    const std::string file = i < files.size() ? files[i] : f.runs[i].name;
    c.runs.push_back({file, fnv1a64_file(file), f.runs[i].rms_misfit, f.runs[i].pgv, std::nullopt, std::nullopt});
    if (f.depth_factor_per_run) {
      c.runs.back().final_depth_factor = f.runs[i].final_depth_factor;
      c.runs.back().final_depth_factor_se = f.runs[i].final_depth_factor_se;
    }
  }
  return c;
}

namespace {
// The smallest and largest PGV of the runs (m/s); none without runs.
std::optional<std::pair<double, double>> pgv_range(const Calibration& c) {
  if (c.runs.empty()) return std::nullopt;
  double lo = c.runs.front().pgv_m_s, hi = lo;
  for (const auto& r : c.runs) lo = std::min(lo, r.pgv_m_s), hi = std::max(hi, r.pgv_m_s);
  return std::pair{lo, hi};
}
}  // namespace

std::string calibration_provenance(const Calibration& c) {
  std::string s = c.source + ": ";
  s += c.status.empty() ? "fit status not recorded" : "fit status " + c.status;
  if (c.quality == "weak") s += ", a WEAK fit (" + std::to_string(c.weak_reasons.size()) + " reason(s), see the note)";
  s += c.constant_se ? ", s.e. of C " + fmt(*c.constant_se) + " m" : ", no s.e. of C";
  if (c.constant_interval)
    s += ", C's 95 % interval over seeds [" + fmt(c.constant_interval->first) + ", " +
         fmt(c.constant_interval->second) + "] m (" + std::to_string(c.constant_interval_resamples) + " refits)";
  if (const auto r = pgv_range(c))
    s +=
        ", " + std::to_string(c.runs.size()) + " runs at PGV " + fmt(r->first, 3) + " .. " + fmt(r->second, 3) + " m/s";
  else
    s += ", no runs recorded (no PGV range)";
  return s + "; no grain size recorded";
}

void apply_calibration(LoadedScene& scene, const Calibration& c) {
  scene.scene.drag = c.drag;
  scene.scene.drag.constant_se = c.constant_se;
  scene.scene.drag.constant_interval = c.constant_interval;
  scene.drag_origin = calibration_provenance(c);
  scene.drag_from_calibration = true;
  if (const auto r = pgv_range(c)) scene.drag_pgv_min = r->first, scene.drag_pgv_max = r->second;
}

std::optional<std::string> calibration_weak_note(const Calibration& c) {
  if (c.quality != "weak") return std::nullopt;
  std::string s = c.source + " is a weak fit, its C not to be trusted as a calibration";
  for (std::size_t i = 0; i < c.weak_reasons.size(); ++i) s += (i ? "; " : ": ") + c.weak_reasons[i];
  return s;
}

std::optional<std::string> calibration_range_note(const Calibration& c, double pgv) {
  const auto r = pgv_range(c);
  if (!r || (pgv >= r->first && pgv <= r->second)) return std::nullopt;
  return "PGV = " + fmt(pgv, 4) + " m/s is outside the PGV range of " + c.source + "'s runs, " + fmt(r->first, 3) +
         " .. " + fmt(r->second, 3) + " m/s: C is extrapolated";
}

void write_calibration(const std::string& path, const Calibration& c) {
  write_atomically(path, [&](std::ostream& os) {
    auto num = [](double x) { return fmt(x, 17); };
    os << "# liquefy " << LIQUEFY_VERSION << " drag calibration (SI units): written by `liquefy fit`, read by\n"
       << "# `liquefy sink --calibration`. *_se are 1 standard error (Gauss-Newton); absent: not fitted.\n\n";
    os << "[drag]\n"
       << "law = " << quoted(std::string(c.drag.law)) << "\n"
       << "constant = " << num(c.drag.constant) << "  # m, C: t_half = (C / PGV) (PGV / pgv_reference)^(1 - n)\n";
    if (c.constant_se) os << "constant_se = " << num(*c.constant_se) << "  # m\n";
    if (c.constant_interval)
      os << "constant_lo = " << num(c.constant_interval->first) << "  # m, C's 95 % interval over seeds: its low end\n"
         << "constant_hi = " << num(c.constant_interval->second) << "  # m, and its high end\n"
         << "constant_interval_resamples = " << c.constant_interval_resamples
         << "  # refits of fit --bootstrap, each on a resample of every grid point's seeds\n";
    os << "pgv_exponent = " << num(c.drag.pgv_exponent) << "  # 1, n\n";
    if (c.pgv_exponent_se) os << "pgv_exponent_se = " << num(*c.pgv_exponent_se) << "  # 1\n";
    bool per_run = false;
    for (const auto& r : c.runs) per_run = per_run || r.final_depth_factor.has_value();
    os << "pgv_reference = " << num(c.drag.pgv_reference) << "  # m/s\n"
       << "final_depth_factor = " << num(c.final_depth_factor)
       << (per_run
               ? "  # 1, h_inf / h_iso: the median of the runs' own factors ([[runs]] final_depth_factor, fitted per run)\n"
               : "  # 1, h_inf / h_iso of the fitted model\n");
    if (c.final_depth_factor_se) os << "final_depth_factor_se = " << num(*c.final_depth_factor_se) << "  # 1\n";
    // [fit]: what a hand-made calibration does not know is left out (the reader allows that).
    os << "\n[fit]\n";
    if (!c.model.empty())
      os << "model = " << quoted(c.model) << "  # sinking model fitted: inertial | overdamped | linear\n";
    if (!c.algorithm.empty())
      os << "algorithm = " << quoted(c.algorithm)
         << "  # GSL_LM (Levenberg-Marquardt, exact sensitivities) or an NLopt name\n";
    os << "evaluations = " << c.evaluations << "  # objective evaluations\n";
    if (!c.status.empty())
      os << "status = " << quoted(c.status) << "  # " << fit::optimize_status_names.choices() << "\n";
    if (!c.quality.empty()) {
      os << "quality = " << quoted(c.quality) << "  # sound | weak: whether the runs are enough to trust C\n";
      if (!c.weak_reasons.empty()) {
        os << "weak_reasons = [";
        for (std::size_t i = 0; i < c.weak_reasons.size(); ++i) os << (i ? ", " : "") << quoted(c.weak_reasons[i]);
        os << "]\n";
      }
    }
    os << "points = " << c.points << "  # fitted trajectory points, all runs\n"
       << "rms_misfit = " << num(c.rms_misfit)
       << "  # 1, chi: sqrt of the mean over runs of each run's mean squared misfit\n";
    if (c.aic) os << "aic = " << num(*c.aic) << "  # 1, n ln(RSS / n) + 2 k\n";
    if (!c.program_version.empty()) os << "program_version = " << quoted(c.program_version) << "\n";
    if (!c.date.empty()) os << "date = " << quoted(c.date) << "  # UTC, ISO 8601\n";
    for (const auto& r : c.runs) {
      os << "\n[[runs]]\n"
         << "file = " << quoted(r.file) << "\n"
         << "fnv1a64 = " << quoted(r.fnv1a64) << "  # FNV-1a 64-bit hash of the file's bytes\n"
         << "rms_misfit = " << num(r.rms_misfit) << "  # 1, chi\n"
         << "pgv_m_s = " << num(r.pgv_m_s) << "  # m/s\n";
      if (r.final_depth_factor)
        os << "final_depth_factor = " << num(*r.final_depth_factor) << "  # 1, h_inf / h_iso fitted for this run\n";
      if (r.final_depth_factor_se) os << "final_depth_factor_se = " << num(*r.final_depth_factor_se) << "  # 1\n";
    }
  });
}

Calibration parse_calibration(std::string_view text, const std::string& source) {
  const toml::table root = parse_toml(text, source);
  CalReader r(source);
  Calibration c;
  c.source = source;
  r.allow_only(root, "", {"drag", "fit", "runs"});
  const toml::table* drag = root.get_as<toml::table>("drag");
  if (!drag) {
    r.problem(root.get("drag"), "drag",
              root.get("drag") ? "must be a table" : "is missing: a calibration needs a [drag] table");
  } else {
    r.allow_only(*drag, "drag.",
                 {"law", "constant", "constant_se", "constant_lo", "constant_hi", "constant_interval_resamples",
                  "pgv_exponent", "pgv_exponent_se", "pgv_reference", "final_depth_factor", "final_depth_factor_se"});
    if (auto law = r.text(*drag, "drag.", "law", false)) {
      bool known = false;
      for (const auto& l : physics::drag_laws())
        if (l.name == *law) c.drag.law = l.name, known = true;
      if (!known) r.problem(drag->get("law"), "drag.law", "= '" + *law + "' is not a drag law: one of pgv");
    }
    // The scene reader's ranges for the law; the factor within the fit's widest bounds.
    namespace lim = scene_limits;
    if (auto x = r.number(*drag, "drag.", "constant", lim::drag_constant.lo, lim::drag_constant.hi, true, true, "m"))
      c.drag.constant = *x;
    c.constant_se = r.number(*drag, "drag.", "constant_se", 0.0, inf, true, false, "m");
    // C's interval over seeds: both ends or neither, 0 < lo <= hi within the scene's range of C.
    const auto lo =
        r.number(*drag, "drag.", "constant_lo", lim::drag_constant.lo, lim::drag_constant.hi, true, false, "m");
    const auto hi =
        r.number(*drag, "drag.", "constant_hi", lim::drag_constant.lo, lim::drag_constant.hi, true, false, "m");
    if (lo.has_value() != hi.has_value())
      r.problem(drag->get(lo ? "constant_lo" : "constant_hi"), lo ? "drag.constant_lo" : "drag.constant_hi",
                "is given without " + std::string(lo ? "drag.constant_hi" : "drag.constant_lo") +
                    ": C's interval needs both ends");
    else if (lo && !(*lo <= *hi))
      r.problem(drag->get("constant_lo"), "drag.constant_lo",
                "= " + fmt(*lo) + " violates constant_lo <= constant_hi = " + fmt(*hi));
    else if (lo)
      c.constant_interval = std::pair{*lo, *hi};
    if (auto n = r.number(*drag, "drag.", "constant_interval_resamples", 1.0, 1e9, true, false, "1"))
      c.constant_interval_resamples = static_cast<long>(*n);
    if (auto x = r.number(*drag, "drag.", "pgv_exponent", 0.0, 5.0, false, false, "1")) c.drag.pgv_exponent = *x;
    c.pgv_exponent_se = r.number(*drag, "drag.", "pgv_exponent_se", 0.0, inf, true, false, "1");
    if (auto x =
            r.number(*drag, "drag.", "pgv_reference", lim::pgv_reference.lo, lim::pgv_reference.hi, true, false, "m/s"))
      c.drag.pgv_reference = *x;
    if (auto x = r.number(*drag, "drag.", "final_depth_factor", 0.0, 10.0, false, false, "1"))
      c.final_depth_factor = *x;
    c.final_depth_factor_se = r.number(*drag, "drag.", "final_depth_factor_se", 0.0, inf, true, false, "1");
  }
  if (const toml::node* fn = root.get("fit")) {
    if (const toml::table* f = fn->as_table()) {
      r.allow_only(*f, "fit.",
                   {"model", "algorithm", "evaluations", "status", "quality", "weak_reasons", "points", "rms_misfit",
                    "aic", "program_version", "date"});
      c.model = r.choice(*f, "fit.", "model", sinking::model_names, false).value_or("");
      c.algorithm = r.text(*f, "fit.", "algorithm", false).value_or("");
      c.status = r.choice(*f, "fit.", "status", fit::optimize_status_names, false).value_or("");
      if (auto q = r.text(*f, "fit.", "quality", false)) {
        if (*q == "sound" || *q == "weak")
          c.quality = *q;
        else
          r.problem(f->get("quality"), "fit.quality", "= '" + *q + "' is not a quality: one of sound | weak");
      }
      if (const toml::node* wn = f->get("weak_reasons")) {
        const toml::array* a = wn->as_array();
        if (!a) r.problem(wn, "fit.weak_reasons", "must be an array of strings");
        for (std::size_t i = 0; a && i < a->size(); ++i) {
          if (const auto* v = a->get(i)->as_string())
            c.weak_reasons.push_back(v->get());
          else
            r.problem(a->get(i), "fit.weak_reasons[" + std::to_string(i) + "]", "must be a string");
        }
      }
      c.evaluations = r.integer(*f, "fit.", "evaluations").value_or(0);
      c.points = r.integer(*f, "fit.", "points").value_or(0);
      c.rms_misfit = r.number(*f, "fit.", "rms_misfit", 0.0, inf, true, false, "1").value_or(0.0);
      c.aic = r.number(*f, "fit.", "aic", -inf, inf, false, false, "1");
      c.program_version = r.text(*f, "fit.", "program_version", false).value_or("");
      c.date = r.text(*f, "fit.", "date", false).value_or("");
    } else {
      r.problem(fn, "fit", "must be a table");
    }
  }
  if (const toml::node* rn = root.get("runs")) {
    const toml::array* runs = rn->as_array();
    if (!runs) r.problem(rn, "runs", "must be an array of tables ([[runs]])");
    for (std::size_t i = 0; runs && i < runs->size(); ++i) {
      const std::string prefix = "runs[" + std::to_string(i) + "].";
      const toml::table* t = runs->get(i)->as_table();
      if (!t) {
        r.problem(runs->get(i), "runs[" + std::to_string(i) + "]", "must be a table");
        continue;
      }
      r.allow_only(*t, prefix,
                   {"file", "fnv1a64", "rms_misfit", "pgv_m_s", "final_depth_factor", "final_depth_factor_se"});
      CalibrationRun run;
      run.file = r.text(*t, prefix, "file", true).value_or("");
      run.fnv1a64 = r.text(*t, prefix, "fnv1a64", true).value_or("");
      if (!run.fnv1a64.empty() && !is_hash(run.fnv1a64))
        r.problem(t->get("fnv1a64"), prefix + "fnv1a64", "= '" + run.fnv1a64 + "' is not 0x followed by 16 hex digits");
      run.rms_misfit = r.number(*t, prefix, "rms_misfit", 0.0, inf, true, false, "1").value_or(0.0);
      run.pgv_m_s = r.number(*t, prefix, "pgv_m_s", 0.0, inf, false, true, "m/s").value_or(0.0);
      // The same range as drag.final_depth_factor.
      run.final_depth_factor = r.number(*t, prefix, "final_depth_factor", 0.0, 10.0, false, false, "1");
      run.final_depth_factor_se = r.number(*t, prefix, "final_depth_factor_se", 0.0, inf, true, false, "1");
      c.runs.push_back(run);
    }
  }
  if (!r.problems.empty()) throw ConfigError(std::move(r.problems));
  return c;
}

Calibration read_calibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_calibration(s.str(), path);
}

}  // namespace liquefy::io
