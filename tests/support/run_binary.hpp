// Runs the real liquefy binary and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace liquefy::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

// A fresh directory under the system's temporary one, named for the test and this process,
// removed with everything in it at the end of its scope.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / ("liquefy_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  // Named after the running test, numbered so that one test may hold several.
  TempDir() : TempDir(unique_name()) {}
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string operator/(const std::string& f) const { return (path / f).string(); }
  [[nodiscard]] std::string file(const std::string& f) const { return *this / f; }
  // Writes `text` as `f` in the directory (bytes as given) and returns its path.
  std::string write(const std::string& f, const std::string& text) const {
    std::ofstream(file(f), std::ios::binary) << text;
    return file(f);
  }
  // The names in the directory, sorted (what a command left behind).
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  static std::string unique_name() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return std::string("test_") + (info ? info->name() : "none") + "_" + std::to_string(counter++);
  }
};

inline bool has(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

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

// Starts liquefy with `args` and sends it `signal` (KILL, TERM, INT) `delay_s` after the shell
// test `when` (e.g. "[ -e x.ckpt ]") first holds, polling every 20 ms; if liquefy ends first
// it is not signalled. Returns its exit code (128 + the signal's number when it was).
// Progress-triggered, not timed, so the signal lands at the same stage on a fast machine and
// a loaded one.
inline RunResult run_signalled_when(const std::string& args, const std::string& when, double delay_s,
                                    const std::string& signal, const std::string& cwd = LIQUEFY_SOURCE_DIR) {
  const std::string script =
      "sh -c 'p=$1; shift; \"$@\" & pid=$!; "
      "while ! (" +
      when +
      ") && kill -0 $pid 2>/dev/null; do sleep 0.02; done; "
      "sleep " +
      std::to_string(delay_s) + "; kill -" + signal + " $pid 2>/dev/null; wait $pid' sh x";
  return run_prefixed(script, args, cwd);
}

// The same with SIGKILL (137 when killed).
inline RunResult run_killed_when(const std::string& args, const std::string& when, double delay_s,
                                 const std::string& cwd = LIQUEFY_SOURCE_DIR) {
  return run_signalled_when(args, when, delay_s, "KILL", cwd);
}

}  // namespace liquefy::test
