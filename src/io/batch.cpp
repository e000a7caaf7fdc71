#include "liquefy/io/batch.hpp"

#include <omp.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "liquefy/core/error.hpp"
#include "liquefy/core/suggest.hpp"
#include "liquefy/io/motion_reader.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/scene_keys.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/record_law.hpp"
#include "liquefy/physics/drag.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/mobility.hpp"
#include "liquefy/sinking/estimate.hpp"

namespace liquefy::io {

struct BatchEngine::RecordCache {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<const LoadedMotion>> by_path;
  std::string directory;  // the batch file's: record paths are relative to it
  // The record at `path` (read once), or the problem reading it.
  std::shared_ptr<const LoadedMotion> get(const std::string& path, std::string& problem) {
    std::lock_guard lock(mutex);
    if (auto it = by_path.find(path); it != by_path.end()) return it->second;
    try {
      auto m = std::make_shared<const LoadedMotion>(read_motion(path));
      by_path.emplace(path, m);
      return m;
    } catch (const Error& e) {
      problem = e.what();
      return nullptr;
    }
  }
};

namespace {

// Fields a column can set: the scene's keys (by their index in scene_keys()), and these.
constexpr int passthrough_field = 1001;  // not a scene key: copied to the output
constexpr int record_field = 1002;       // shaking.record: a record's path, relative to the batch file's directory
constexpr int target_pga_field = 1003;   // shaking.target_pga_g: the record scaled to this PGA (g)
constexpr std::size_t max_reported_problems = 20;
constexpr std::size_t rows_per_block = 1024;  // a thread's unit of work; output kept per block

// "kg/m^3" -> "_kg_m3", "m/s" -> "_m_s", "Hz" -> "_Hz", "1" or none -> "": the project's CSV units.
std::string unit_suffix(std::string_view unit) {
  if (unit == "1" || unit.empty()) return "";
  std::string s = "_";
  for (char c : unit)
    if (c == '/')
      s += '_';
    else if (c != '^')
      s += c;
  return s;
}

std::string column_name(const KeyInfo& k) {
  return std::string(k.table) + "." + std::string(k.key) + unit_suffix(k.unit);
}

// Whether a key is a column of a batch over a scene with this intruder shape.
bool is_column(const KeyInfo& k, const physics::Shape& s) { return k.batch && fits(k.shapes, s.kind); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool skipped_line(std::string_view line) {
  const auto t = trim(line);
  return t.empty() || t.front() == '#';
}

// A whole field as a double, or nothing ("1e3" yes, "1e3x", "", "0x10" no).
std::optional<double> parse_number(std::string_view s) {
  double x = 0.0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, x);
  if (ec != std::errc() || p != end || s.empty()) return std::nullopt;
  return x;
}

void append_number(std::string& out, double x) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, p);
}

void append_optional(std::string& out, const std::optional<double>& x) {
  if (x) append_number(out, *x);
}

// One output row's values.
struct RowResult {
  physics::Regime regime = physics::Regime::rigid;
  double gamma = 0, pgv = 0;
  std::optional<double> h_eq, t_half;
  double h_final = 0, settlement = 0, h_max = 0, t_h_max = 0;
  std::optional<double> t_full_immersion, settlement_low, settlement_high;
  double drag_constant = 0;
  std::string_view drag_source, model, status;
  std::string integrator;  // a copy: the report it comes from is gone when the row is written
  std::string notes;
};

// One output row: line,regime,gamma,pgv_m_s,h_eq_m,t_half_s,h_final_m,settlement_m,model,status,
// h_max_m,t_h_max_s,t_full_immersion_s,drag_constant_m,drag_constant_source,settlement_low_m,
// settlement_high_m,notes.
void append_row(std::string& out, long line_no, const RowResult& r) {
  char num[24];
  const auto end = std::to_chars(num, num + sizeof num, line_no).ptr;
  out.append(num, end).append(",").append(physics::regime_names.name(r.regime)).append(",");
  append_number(out, r.gamma);
  out += ',';
  append_number(out, r.pgv);
  out += ',';
  append_optional(out, r.h_eq);
  out += ',';
  append_optional(out, r.t_half);
  out += ',';
  append_number(out, r.h_final);
  out += ',';
  append_number(out, r.settlement);
  out.append(",").append(r.model);
  if (!r.integrator.empty()) out.append("/").append(r.integrator);
  out.append(",").append(r.status).append(",");
  append_number(out, r.h_max);
  out += ',';
  append_number(out, r.t_h_max);
  out += ',';
  append_optional(out, r.t_full_immersion);
  out += ',';
  append_number(out, r.drag_constant);
  out.append(",").append(r.drag_source).append(",");
  append_optional(out, r.settlement_low);
  out += ',';
  append_optional(out, r.settlement_high);
  out.append(",").append(r.notes);
}

// Every input is range-checked, so a non-finite number here is a bug upstream: the row
// fails (the batch exits 3, no results file) rather than writing a NaN.
template <class Block>
bool finite_row(Block& b, long line_no, double gamma, double pgv, const std::optional<double>& h_eq,
                const std::optional<double>& t_half, double h_final, double settlement) {
  const bool ok = std::isfinite(gamma) && std::isfinite(pgv) && std::isfinite(h_final) && std::isfinite(settlement) &&
                  (!h_eq || std::isfinite(*h_eq)) && (!t_half || std::isfinite(*t_half));
  if (!ok && b.numerical.empty())
    b.numerical = "non-finite result (h_final = " + fmt(h_final) + " m, settlement = " + fmt(settlement) + " m)",
    b.numerical_line = line_no;
  return ok;
}

// The file's lines in chunks: an fread buffer that holds the rows of one chunk.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "rb"), &std::fclose) {
    if (!f_) throw IoError(path, "cannot be read (no such file, or no permission)");
    // A UTF-8 byte-order mark (a spreadsheet's "CSV UTF-8") is not part of the first column's name.
    fill();
    if (buf_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
  }
  // The next line that is not skipped, or false at the end of the file. The view is valid
  // until the next call.
  bool next_line(std::string_view& line, long& line_no) {
    compact();
    return next(line, line_no);
  }
  // Up to `n` rows into `rows`, offsets into text(); false once nothing is left.
  bool next_rows(std::size_t n, std::vector<BatchEngine::Row>& rows) {
    rows.clear();
    compact();
    std::string_view line;
    long no = 0;
    while (rows.size() < n && next(line, no))
      rows.push_back({no, static_cast<std::size_t>(line.data() - buf_.data()), line.size()});
    return !rows.empty();
  }
  [[nodiscard]] std::string_view text() const { return {buf_.data(), buf_.size()}; }

 private:
  // Drops the consumed bytes: called only when no row refers to them.
  void compact() {
    buf_.erase(0, pos_);
    pos_ = 0;
  }
  bool next(std::string_view& line, long& line_no) {
    for (;;) {
      const char* start = buf_.data() + pos_;
      const void* nl = std::memchr(start, '\n', buf_.size() - pos_);
      if (!nl && !eof_) {
        fill();
        continue;
      }
      if (!nl && pos_ == buf_.size()) return false;
      const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : buf_.size() - pos_;
      line = std::string_view(buf_.data() + pos_, len);
      pos_ += len + (nl ? 1 : 0);
      ++line_;
      if (skipped_line(line)) continue;
      line_no = line_;
      // The view must survive fill() calls for later rows of the chunk: offsets are used.
      return true;
    }
  }
  void fill() {
    constexpr std::size_t block = 1 << 20;
    const std::size_t old = buf_.size();
    buf_.resize(old + block);
    const std::size_t got = std::fread(buf_.data() + old, 1, block, f_.get());
    buf_.resize(old + got);
    if (got < block) {
      if (std::ferror(f_.get())) throw IoError(path_, "read failed");
      eof_ = true;
    }
  }

  std::string path_;
  std::unique_ptr<std::FILE, decltype(&std::fclose)> f_;
  std::string buf_;
  std::size_t pos_ = 0;
  long line_ = 0;
  bool eof_ = false;
};

std::string allowed_columns(const physics::Scene& scene) {
  std::string s;
  for (const auto& c : batch_column_names(scene)) s += (s.empty() ? "" : ", ") + c;
  return s;
}

}  // namespace

std::vector<std::string> batch_column_names(const physics::Scene& scene) {
  std::vector<std::string> out;
  for (const auto& k : scene_keys())
    if (is_column(k, scene.intruder.shape)) out.push_back(column_name(k));
  return out;
}

BatchEngine::BatchEngine(const LoadedScene& base, std::string file, std::string_view header, long header_line,
                         std::string_view id_column)
    : base_(base), file_(std::move(file)) {
  const std::string where = file_ + ":" + std::to_string(header_line);
  std::vector<ConfigProblem> problems;
  const auto keys = scene_keys();
  bool amplitude = false, frequency = false, fraction = false, record_column = false, target_column = false;
  const auto tables = key_tables();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = header.find(',', start);
    const std::string name(
        trim(header.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    int field = -1;
    for (std::size_t i = 0; i < keys.size() && field < 0; ++i)
      if (keys[i].batch && column_name(keys[i]) == name) field = static_cast<int>(i);
    // A record's path and its scaling are not set on the scene: the row reads the record.
    if (field >= 0 && keys[field].key == "record")
      field = record_field;
    else if (field >= 0 && keys[field].key == "target_pga")
      field = target_pga_field;
    // A column that names no scene table (a site id, a comment) is copied to the output as it
    // is, as is --id-column's; one that names a table must be one of its keys (a typo is refused).
    const auto dot = name.find('.');
    const std::string table = dot == std::string::npos ? "" : name.substr(0, dot);
    const bool scene_table = std::find(tables.begin(), tables.end(), table) != tables.end();
    if (field < 0 && !name.empty() && (!scene_table || name == id_column)) field = passthrough_field;
    const auto output_names = output_columns();
    if (field == passthrough_field && std::find(output_names.begin(), output_names.end(), name) != output_names.end()) {
      problems.push_back({where, name, "is also a column of the results: rename it (copied columns keep their names)"});
    } else if (field == passthrough_field &&
               std::any_of(columns_.begin(), columns_.end(), [&](const BatchColumn& c) { return c.name == name; })) {
      problems.push_back({where, name, "is given twice"});
    } else if (field == passthrough_field) {
      columns_.push_back({name, field});
      passthrough_.push_back(columns_.size() - 1);
    } else if (field >= 0 && field < static_cast<int>(keys.size()) &&
               !is_column(keys[field], base.scene.intruder.shape)) {
      problems.push_back({where, name,
                          "does not apply to the scene's intruder (" +
                              std::string(physics::shape_names.name(base.scene.intruder.shape.kind)) +
                              "); allowed columns: " + allowed_columns(base.scene)});
    } else if (field < 0) {
      problems.push_back({where, name.empty() ? "(empty column name)" : name,
                          "is not a column of a batch: allowed columns (table.key_unit): " +
                              allowed_columns(base.scene) + did_you_mean(name, batch_column_names(base.scene))});
    } else if (std::any_of(columns_.begin(), columns_.end(), [&](const BatchColumn& c) { return c.field == field; })) {
      problems.push_back({where, name, "is given twice"});
    } else {
      columns_.push_back({name, field});
      record_column |= field == record_field;
      target_column |= field == target_pga_field;
      if (field < static_cast<int>(keys.size())) {
        const auto key = keys[field].key;
        amplitude |= key == "amplitude";
        frequency |= key == "frequency";
        fraction |= key == "immersed_fraction";
        sets_depth_ |= key == "initial_depth";
        sets_constant_ |= keys[field].table == "drag" && key == "constant";
      }
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (passthrough_.size() > max_copied_columns)
    problems.push_back({where, columns_[passthrough_.back()].name,
                        "is one copied column too many: at most " + std::to_string(max_copied_columns) +
                            " columns that are not scene keys"});
  if (!id_column.empty() &&
      std::none_of(columns_.begin(), columns_.end(), [&](const BatchColumn& c) { return c.name == id_column; }) &&
      problems.empty())
    problems.push_back({where, "--id-column",
                        "= '" + std::string(id_column) + "' is not a column of the header: its columns are " +
                            std::string(trim(header))});
  if (fraction && sets_depth_)
    problems.push_back({where, "intruder.initial_depth_m", "and intruder.immersed_fraction both given: give one"});
  if (target_column && !record_column && !base.record)
    problems.push_back({where, "shaking.target_pga_g",
                        "scales a record: give a shaking.record column, or a scene with shaking.record"});
  if (record_column && (amplitude || frequency))
    problems.push_back({where, amplitude ? "shaking.amplitude_m" : "shaking.frequency_Hz",
                        "and shaking.record both given: a record gives its own peak and length"});
  if (!base.scene.shaking && !(amplitude && frequency) && !record_column)
    problems.push_back(
        {where, "shaking.amplitude_m",
         "the scene has no [shaking]: the batch needs both shaking.amplitude_m and shaking.frequency_Hz columns"});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  if (!base_.scene.shaking) base_.scene.shaking = physics::Shaking{};
  records_ = std::make_shared<RecordCache>();
  records_->directory = std::filesystem::path(file_).parent_path().string();
  const auto& s = base.scene.intruder.shape;
  base_fraction_ = physics::immersed_volume(s, base.scene.intruder.initial_depth) / physics::volume(s);
  base_source_ = base.drag_from_calibration ? "calibration" : base.drag_origin.empty() ? "default" : "scene";
}

std::vector<std::string> BatchEngine::output_columns() {
  return {"line",
          "regime",
          "gamma",
          "pgv_m_s",
          "h_eq_m",
          "t_half_s",
          "h_final_m",
          "settlement_m",
          "model",
          "status",
          "h_max_m",
          "t_h_max_s",
          "t_full_immersion_s",
          "drag_constant_m",
          "drag_constant_source",
          "settlement_low_m",
          "settlement_high_m",
          "notes"};
}

std::string BatchEngine::output_header() const {
  std::string h = "# liquefy " LIQUEFY_VERSION " sink --batch\n# scene: " + base_.source + "\n# sites: " + file_ + "\n";
  h += "# units: line input line number, regime rigid|hl|gel, gamma PGA/g (1), pgv_m_s peak ground velocity (m/s), "
       "h_eq_m isostatic depth (m; empty: none), t_half_s linearized half-life (s; empty: none), h_final_m immersed "
       "depth at the end of shaking or when settled (m), settlement_m h_final - h0 (m), model model/integrator "
       "(none: no sinking), status how the sinking ended, h_max_m deepest h (m), t_h_max_s when first reached (s), "
       "t_full_immersion_s when h first reached the intruder's height (s; empty: never), drag_constant_m C (m), "
       "drag_constant_source default|scene|calibration|column, settlement_low_m settlement_high_m smallest and largest "
       "settlement at C -+ 2 s.e. and C (m; empty: no s.e.), notes '; '-separated; then the input's columns that "
       "are not scene keys, copied\n";
  h += "# drag: C from " + std::string(base_source_) +
       (base_.drag_origin.empty() ? std::string(" (the paper's 0.02 m)") : " (" + base_.drag_origin + ")") + "\n";
  std::string names;
  for (const auto& c : output_columns()) names += (names.empty() ? "" : ",") + c;
  for (const std::size_t i : passthrough_) names += "," + columns_[i].name;
  h += names + "\n";
  return h;
}

void BatchEngine::run_row(std::string_view line, long line_no, Block& b) const {
  auto problem = [&](const std::string& key, std::string message) {
    if (b.problems.size() < max_reported_problems)
      b.problems.push_back({file_ + ":" + std::to_string(line_no), key, std::move(message)});
    else if (b.problems.size() == max_reported_problems)
      b.problems.push_back(
          {file_, "",
           "... and more bad rows (only the first " + std::to_string(max_reported_problems) + " are listed)"});
  };
  const auto keys = scene_keys();
  physics::Scene sc = base_.scene;
  std::optional<double> fraction, depth, target_pga;
  std::string record_path;
  // The copied columns' fields, in header order (at most max_copied_columns).
  std::string_view copied[max_copied_columns];
  std::size_t copied_n = 0;
  std::size_t start = 0, n = 0;
  bool bad = false;
  for (;; ++n) {
    const std::size_t comma = line.find(',', start);
    const std::string_view field =
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (n < columns_.size()) {
      const auto& col = columns_[n];
      if (col.field == passthrough_field) {
        copied[copied_n++] = field;
      } else if (col.field == record_field) {
        if (field.empty())
          problem(col.name, "is empty: give a record's path (relative to the batch file)"), bad = true;
        else
          record_path = std::string(field);
      } else if (col.field == target_pga_field) {
        const KeyInfo* k = find_key("shaking", "target_pga");
        const auto x = parse_number(field);
        if (!x || !k->range.contains(*x))
          problem(col.name, "= '" + std::string(field) + "' violates " + k->range.text("target_pga") + " (g)"),
              bad = true;
        else
          target_pga = *x;
      } else if (const auto& k = keys[col.field]; k.type == KeyType::boolean) {
        const auto set = std::get<void (*)(physics::Scene&, bool)>(k.set);
        if (field == "true" || field == "1")
          set(sc, true);
        else if (field == "false" || field == "0")
          set(sc, false);
        else
          problem(col.name, "= '" + std::string(field) + "' is not true, false, 1 or 0"), bad = true;
      } else {
        const auto x = parse_number(field);
        if (!x) {
          problem(col.name, "= '" + std::string(field) + "' is not a number (" + std::string(k.unit) + ", " +
                                k.range.text(std::string(k.key)) + ")");
          bad = true;
        } else if (!k.range.contains(*x)) {
          problem(col.name, "= " + std::string(field) + " violates " + k.range.text(std::string(k.key)));
          bad = true;
        } else if (k.key == "immersed_fraction")
          fraction = *x;
        else if (k.key == "initial_depth")
          depth = *x;
        else
          std::get<void (*)(physics::Scene&, double)>(k.set)(sc, *x);
      }
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (n + 1 != columns_.size()) {
    problem("", "has " + std::to_string(n + 1) + " fields, the header has " + std::to_string(columns_.size()));
    return;
  }
  if (bad) return;
  auto& in = sc.intruder;
  // A row that resizes the intruder keeps the scene's immersed fraction unless it gives one.
  if (depth) {
    const Range r = initial_depth_range(in.shape);
    if (!r.contains(*depth))
      return problem("intruder.initial_depth_m", "= " + fmt(*depth) + " violates " + r.text("initial_depth"));
    in.initial_depth = *depth;
  } else {
    in.initial_depth =
        physics::depth_for_immersed_volume(in.shape, fraction.value_or(base_fraction_) * physics::volume(in.shape));
  }
  for (const auto& p : relation_problems(sc.medium, in.initial_depth)) bad = true, problem(p.key, p.message);
  if (const auto p = buoyancy_problem(sc.medium, in)) bad = true, problem("intruder.density_kg_m3", p->message);
  if (sc.shaking)
    if (const auto p = gamma_problem(sc.shaking->amplitude, sc.shaking->frequency))
      bad = true, problem("shaking.amplitude_m", p->message);
  if (bad) return;

  // A record (the row's, or the scene's): its equivalent sine is the shaking, its mobility
  // drives run_sink (as `sink` under a record does).
  std::optional<physics::Mobility> mobility;
  if (!record_path.empty() || (base_.record && target_pga)) {
    motion::GroundMotion m;
    std::string source;
    if (!record_path.empty()) {
      const std::filesystem::path given(record_path);
      source = given.is_absolute() || records_->directory.empty()
                   ? record_path
                   : (std::filesystem::path(records_->directory) / given).string();
      std::string why;
      const auto loaded = records_->get(source, why);
      if (!loaded) return problem("shaking.record", "= '" + record_path + "': " + why);
      m = loaded->motion;
    } else {
      source = base_.record->path;
      m = base_.record->prepared.motion;
    }
    if (target_pga) {
      try {
        m = motion::scaled_to_pga(m, *target_pga);
      } catch (const ConfigError& err) {
        return problem("shaking.target_pga_g", err.problems().front().message);
      }
    }
    double pga = 0.0, pgv = 0.0;
    for (double x : m.a) pga = std::max(pga, std::abs(x));
    for (double v : motion::baseline_correct(m).v) pgv = std::max(pgv, std::abs(v));
    if (!(pga > 0.0 && pgv > 0.0))
      return problem("shaking.record", "= '" + record_path + "' has no motion: nothing shakes");
    sc.shaking = physics::implied_sine(pga, pgv);
    sc.shaking->duration = m.duration();
    if (const auto p = gamma_problem(sc.shaking->amplitude, sc.shaking->frequency))
      return problem("shaking.record", p->message);
    const auto th = physics::compute_thresholds(sc.medium, in.shape, in.density, in.initial_depth);
    const std::string law = base_.record_law.empty() ? std::string(motion::default_record_law) : base_.record_law;
    mobility = motion::record_mobility(law, m, {th.gamma_hl, sc.drag});
    mobility->source = source;
  } else if (base_.record) {
    const auto th = physics::compute_thresholds(sc.medium, in.shape, in.density, in.initial_depth);
    const std::string law = base_.record_law.empty() ? std::string(motion::default_record_law) : base_.record_law;
    mobility = motion::record_mobility(law, base_.record->prepared.motion, {th.gamma_hl, sc.drag});
    mobility->source = base_.record->path;
  }

  RowResult res;
  res.drag_constant = sc.drag.constant;
  // Both sides string_view: "column" : a std::string would make a temporary string to view.
  res.drag_source = sets_constant_ ? std::string_view("column") : std::string_view(base_source_);
  auto e = sinking::estimate_sink(sc, base_.solver);
  // Under a record the closed forms of a sine do not apply: every row integrates.
  if (mobility) e.path = sinking::EstimatePath::needs_integration;
  res.regime = e.regime;
  res.gamma = e.gamma;
  res.pgv = e.pgv;
  const double height = physics::shape_height(in.shape);
  bool moves = false;
  if (e.path == sinking::EstimatePath::needs_integration) {
    sinking::SinkReport r;
    try {
      r = mobility ? sinking::run_sink(sc, base_.solver, *mobility) : sinking::run_sink(sc, base_.solver);
    } catch (const ConfigError& err) {
      for (const auto& p : err.problems()) problem(p.key, p.message);
      return;
    } catch (const NumericalError& err) {
      if (b.numerical.empty()) b.numerical = err.what(), b.numerical_line = line_no;
      return;
    }
    if (!sinking::is_success(r.result.status)) {
      if (b.numerical.empty())
        b.numerical = r.choice.integrator + ": " + std::string(sinking::status_names.name(r.result.status)) +
                      " at t = " + fmt(r.result.t_reached) + " s: " + r.result.message,
        b.numerical_line = line_no;
      return;
    }
    res.h_eq = r.h_eq, res.t_half = r.t_half, res.h_final = r.h_final, res.settlement = r.settlement;
    res.h_max = r.h_max, res.t_h_max = r.t_h_max, res.t_full_immersion = r.result.t_full_immersion;
    res.settlement_low = r.settlement_low, res.settlement_high = r.settlement_high;
    res.status = sinking::status_names.name(r.result.status);
    res.model = r.choice.model ? sinking::model_names.name(*r.choice.model) : "none";
    if (r.choice.model) res.integrator = r.choice.integrator;
    moves = r.choice.model.has_value();
    ++b.integrated;
  } else {
    res.h_eq = e.h_eq, res.t_half = e.t_half, res.h_final = e.h_final, res.settlement = e.settlement;
    res.status = sinking::status_names.name(e.status);
    res.model = "none";
    if (e.model) res.model = sinking::model_names.name(*e.model), res.integrator = e.integrator;
    moves = e.model.has_value();
    // The analytic motion is monotone (first-order models, or a non-oscillating box): the
    // deepest point is at one end.
    res.h_max = std::max(e.h0, e.h_final);
    res.t_h_max = e.h_final > e.h0 ? e.t_end : 0.0;
    if (e.h0 >= height) res.t_full_immersion = 0.0;
    if (sc.drag.uncertain()) {
      // The settlement at the two ends of C's interval through whichever path answers it.
      double lo = e.settlement, hi = e.settlement;
      bool ok = true;
      if (moves && !sc.drag.exact())
        for (const double sign : {-1.0, 1.0}) {
          const physics::Scene other = sinking::drag_interval_scene(sc, sign);
          const auto o = sinking::estimate_sink(other, base_.solver);
          double settlement = o.settlement;
          if (o.path == sinking::EstimatePath::needs_integration) {
            try {
              const auto r = sinking::run_sink(other, base_.solver);
              ok = ok && sinking::is_success(r.result.status);
              settlement = r.settlement;
            } catch (const std::exception&) {
              ok = false;
            }
          }
          lo = std::min(lo, settlement), hi = std::max(hi, settlement);
        }
      if (ok) res.settlement_low = lo, res.settlement_high = hi;
    }
    ++b.analytic;
  }
  if (!finite_row(b, line_no, res.gamma, res.pgv, res.h_eq, res.t_half, res.h_final, res.settlement)) return;
  // Short notes without commas, "; " between them (README "Batches of sites").
  auto note = [&](std::string_view text) { res.notes.append(res.notes.empty() ? "" : "; ").append(text); };
  if (res.regime == physics::Regime::gel && sc.medium.saturated) note("G.E.L.: outside the calibrated range");
  if (res.settlement < 0.0) note("uplift: settlement < 0 (the intruder rose)");
  if (moves && physics::drag_scale_note(sc.drag, in.shape))
    note("C is the paper's 0.02 m: intruder outside its calibrated scale");
  if (moves && base_.drag_pgv_min && !sets_constant_ &&
      (res.pgv < *base_.drag_pgv_min || res.pgv > *base_.drag_pgv_max))
    note("PGV outside the calibration's runs: C extrapolated");
  if (sc.drag.uncertain() && !res.settlement_low)
    note("no settlement interval: a run at an end of C's interval failed");
  if (res.status == sinking::status_names.name(sinking::IntegrationStatus::time_cap)) note("time cap: not settled");
  append_row(b.out, line_no, res);
  for (std::size_t i = 0; i < copied_n; ++i) b.out.append(",").append(copied[i]);
  b.out += '\n';
  ++b.regime_count[static_cast<int>(e.regime)];
}

void BatchEngine::run_chunk(std::string_view text, const std::vector<Row>& rows, int threads, std::string& out) {
  const std::size_t nblocks = (rows.size() + rows_per_block - 1) / rows_per_block;
  if (blocks_.size() < nblocks) blocks_.resize(nblocks);
    // Rows whose ODE runs take far longer than the analytic ones: blocks handed out dynamically.
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t k = 0; k < nblocks; ++k) {
    Block& b = blocks_[k];
    b.out.clear();
    b.problems.clear();
    b.numerical.clear();
    b.analytic = b.integrated = 0;
    std::fill(std::begin(b.regime_count), std::end(b.regime_count), 0);
    const std::size_t end = std::min(rows.size(), (k + 1) * rows_per_block);
    for (std::size_t i = k * rows_per_block; i < end; ++i) {
      try {
        run_row(text.substr(rows[i].begin, rows[i].size), rows[i].line, b);
      } catch (const std::exception& e) {  // nothing may leave an OpenMP region
        if (b.numerical.empty()) b.numerical = e.what(), b.numerical_line = rows[i].line;
      }
    }
  }
  std::vector<ConfigProblem> problems;
  for (std::size_t k = 0; k < nblocks; ++k) {
    const Block& b = blocks_[k];
    for (const auto& p : b.problems)
      if (problems.size() < max_reported_problems) problems.push_back(p);
    if (!b.numerical.empty() && problems.empty())
      throw NumericalError("sink --batch", file_ + ":" + std::to_string(b.numerical_line), "row failed", b.numerical);
  }
  if (!problems.empty()) throw ConfigError(std::move(problems));
  for (std::size_t k = 0; k < nblocks; ++k) {
    const Block& b = blocks_[k];
    out += b.out;
    analytic += b.analytic;
    integrated += b.integrated;
    for (int r = 0; r < 3; ++r) regime_count[r] += b.regime_count[r];
  }
  rows_done += rows.size();
}

std::size_t count_batch_rows(const std::string& path) {
  LineReader reader(path);
  std::vector<BatchEngine::Row> rows;
  std::size_t n = 0;
  while (reader.next_rows(1 << 16, rows)) n += rows.size();
  return n == 0 ? 0 : n - 1;  // the header
}

BatchSummary run_batch(const LoadedScene& base, const std::string& input, const std::string& output,
                       const BatchOptions& options) {
  LineReader reader(input);
  std::string_view header;
  long header_line = 0;
  if (!reader.next_line(header, header_line))
    throw ConfigError(input, "",
                      "is empty: give a header line of columns, e.g. " + batch_column_names(base.scene).front() +
                          ",shaking.amplitude_m, then one row of values per scene");
  BatchEngine engine(base, input, header, header_line, options.id_column);
  std::vector<BatchEngine::Row> rows;
  if (!reader.next_rows(options.chunk_rows, rows))
    throw ConfigError(input, "", "has a header but no rows: give one row of values per scene");
  std::string out;
  write_atomically(output, [&](std::ostream& os) {
    os << engine.output_header();
    do {
      out.clear();
      engine.run_chunk(reader.text(), rows, std::max(1, options.threads), out);
      os.write(out.data(), static_cast<std::streamsize>(out.size()));
      if (options.progress) options.progress(engine.rows_done);
    } while (reader.next_rows(options.chunk_rows, rows));
  });
  BatchSummary s;
  s.scene = base.source;
  s.input = input;
  s.output = output;
  s.rows = engine.rows_done;
  s.analytic = engine.analytic;
  s.integrated = engine.integrated;
  s.rigid = engine.regime_count[0];
  s.hl = engine.regime_count[1];
  s.gel = engine.regime_count[2];
  s.threads = std::max(1, options.threads);
  return s;
}

std::string BatchSummary::summary() const {
  std::string s;
  s += "scene        " + scene + "\n";
  s += "sites        " + input + ": " + std::to_string(rows) + " rows\n";
  s += "regimes      rigid " + std::to_string(rigid) + ", hl " + std::to_string(hl) + ", gel " + std::to_string(gel) +
       "\n";
  s += "models       " + std::to_string(analytic) + " analytic (no sinking, or the closed form), " +
       std::to_string(integrated) + " integrated (run_sink)\n";
  s += "threads      " + std::to_string(threads) + "\n";
  s += "wrote        " + output + "\n";
  return s;
}

}  // namespace liquefy::io
