// `liquefy sink SCENE --batch sites.csv`: one scene per CSV row, each column overriding one
// scene key, evaluated through the per-scene estimate (sinking/estimate.hpp) where it is
// analytic and through run_sink where only an ODE answers. SI units.
//
// Input: '#' lines and blank lines are skipped; the first other line names the columns,
// each `table.key` with its SI unit appended as in every liquefy CSV (`shaking.amplitude_m`,
// `shaking.frequency_Hz`, `intruder.density_kg_m3`, `drag.pgv_reference_m_s`); pure numbers
// have no suffix (`medium.friction`), `medium.saturated` takes true/false/1/0. Every value
// is checked against the range the scene reader applies (io/scene_keys.hpp).
// Output: one row per input row, in input order:
//   line,regime,gamma,pgv_m_s,h_eq_m,t_half_s,h_final_m,settlement_m,model,status
// (an empty h_eq_m / t_half_s: none). A bad row stops the batch: no output file.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_reader.hpp"

namespace liquefy::io {

// One input column: which scene field it sets.
struct BatchColumn {
  std::string name;  // as in the header, e.g. "shaking.amplitude_m"
  int field = 0;     // internal index of the scene field
};

// The columns a batch over this scene accepts, as they are spelled in a header.
std::vector<std::string> batch_column_names(const physics::Scene& scene);

// A chunk's worth of rows: evaluates them across `threads` and appends their output rows,
// in order, to `out`. The engine keeps no state between chunks but its buffers.
class BatchEngine {
 public:
  // `header` is the header line, at `header_line` of `file`; throws ConfigError for an
  // unknown or repeated column, or one that does not fit the scene (radius for a box).
  // `id_column`: a column that must be in the header and is copied to the output (as every
  // column that names no scene table is), even if it looks like a scene key.
  BatchEngine(const LoadedScene& base, std::string file, std::string_view header, long header_line,
              std::string_view id_column = {});
  // The output's own columns, before the copied ones.
  static std::vector<std::string> output_columns();

  struct Row {
    long line;                // 1-based line number in the file
    std::size_t begin, size;  // the line's bytes in the chunk's text
  };
  // Evaluates `rows` (slices of `text`) and appends their CSV lines to `out`. Throws
  // ConfigError (every bad row of the chunk, at most 20) or NumericalError (the first row
  // whose ODE failed); `out` is then incomplete and must be discarded.
  void run_chunk(std::string_view text, const std::vector<Row>& rows, int threads, std::string& out);

  // Evaluation counts so far.
  std::size_t rows_done = 0, analytic = 0, integrated = 0;
  std::size_t regime_count[3] = {0, 0, 0};  // rigid, hl, gel

  // The output's '#' header lines and column line.
  [[nodiscard]] std::string output_header() const;

 private:
  LoadedScene base_;
  std::string file_;
  std::vector<BatchColumn> columns_;
  double base_fraction_ = 0;  // 1, V_im(h0) / V of the scene, kept when a row resizes the intruder
  bool sets_depth_ = false;
  bool sets_constant_ = false;            // a drag.constant_m column
  std::vector<std::size_t> passthrough_;  // indices into columns_ of the copied columns
  // Records named by a shaking.record column, read once each (rows run in threads).
  struct RecordCache;
  std::shared_ptr<RecordCache> records_;
  std::string base_source_;  // default | scene | calibration: where the scene's C came from
  struct Block {
    std::string out;
    std::vector<ConfigProblem> problems;
    std::string numerical;  // first numerical failure, "" if none
    long numerical_line = 0;
    std::size_t analytic = 0, integrated = 0, regime_count[3] = {0, 0, 0};
  };
  std::vector<Block> blocks_;
  void run_row(std::string_view line, long line_no, Block& b) const;
};

// Columns that name no scene key, copied from each row to its output row: at most this many.
inline constexpr std::size_t max_copied_columns = 64;

struct BatchOptions {
  int threads = 1;
  std::string id_column;           // --id-column: a column that must exist, copied to the output
  std::size_t chunk_rows = 65536;  // rows read, evaluated and written at a time: bounds memory
  // Called after each chunk with the rows done so far.
  std::function<void(std::size_t rows_done)> progress;
};

struct BatchSummary {
  std::string scene, input, output;
  std::size_t rows = 0, analytic = 0, integrated = 0;
  std::size_t rigid = 0, hl = 0, gel = 0;
  int threads = 1;
  [[nodiscard]] std::string summary() const;
};

// Rows of a batch file (lines that are neither blank, '#', nor the header): for a progress
// bar's total. Throws ConfigError if it cannot be read.
std::size_t count_batch_rows(const std::string& path);

// Reads `input` in chunks, evaluates every row over the scene `base` and writes `output`
// atomically (nothing on any error). Throws ConfigError (bad file or row), NumericalError,
// IoError.
BatchSummary run_batch(const LoadedScene& base, const std::string& input, const std::string& output,
                       const BatchOptions& options);

}  // namespace liquefy::io
