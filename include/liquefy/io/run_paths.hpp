// Which trajectory CSVs a list of PATH arguments names (analyze, phase, fit, and the Python
// module alike), and whether two paths are one file: one owner for both rules, so every
// caller refuses a missing path with the same message.
#pragma once

#include <string>
#include <vector>

namespace liquefy::io {

// Whether two paths name one file: the same file on disk where both exist (links included),
// else the same normalized absolute path.
bool same_file(const std::string& a, const std::string& b);

// analyze's and phase's rule: files as given, directories as every *.csv in them except
// index.csv (the sweep's), sorted; paths in `skip` (the command's outputs) are left out. A
// path that does not exist, or a directory without runs, is a ConfigError (key PATH).
std::vector<std::string> expand_run_paths(const std::vector<std::string>& paths,
                                          const std::vector<std::string>& skip = {});

// fit's rule: the same, with the problems under the key `paths` and any existing
// non-directory taken as a file only when it is a regular file.
std::vector<std::string> expand_fit_paths(const std::vector<std::string>& paths);

}  // namespace liquefy::io
