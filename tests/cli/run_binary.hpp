// Runs the real liquefy binary and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace liquefy::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `prefix 'liquefy' args` through the shell in `cwd`: `args` in shell syntax, `prefix`
// a shell prefix for the liquefy process only ("PATH=/nonexistent", "timeout -s KILL 3").
inline RunResult run_prefixed(const std::string& prefix, const std::string& args,
                              const std::string& cwd = LIQUEFY_SOURCE_DIR) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("liquefy_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / ("out" + std::to_string(counter))).string();
  const std::string err = (dir / ("err" + std::to_string(counter++))).string();
  const std::string cmd = "cd '" + cwd + "' && " + prefix + (prefix.empty() ? "" : " ") + "'" LIQUEFY_BINARY "' " +
                          args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

inline RunResult run_liquefy(const std::string& args, const std::string& cwd = LIQUEFY_SOURCE_DIR) {
  return run_prefixed("", args, cwd);
}

}  // namespace liquefy::test
