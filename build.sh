#!/usr/bin/env bash
# Builds liquefy on Debian 12: installs the Debian packages that are missing, configures
# and compiles into build/, then runs one job.
#   ./build.sh         build, then run the bundled lab scene (writes build/lab.csv, build/lab.png)
#   ./build.sh test    build, then run the default test suite (every ctest label but `slow`)
#   ./build.sh bench   build, then run the benchmarks (figures in README.md)
#   ./build.sh sanitize  build with AddressSanitizer + UBSan into build-sanitize/, run the
#                        default test suite there (CI runs it after `test`)
#   ./build.sh fuzz    build the libFuzzer targets with clang into build-fuzz/ and run each
#                      for LIQUEFY_FUZZ_SECONDS (default 60) from the committed seeds
#   ./build.sh browser build, install chromium, then run the `browser` tests (the lesson page
#                      in a headless browser; `test` skips them where chromium is missing)
#   ./build.sh slurm   build, install slurm-wlm and munge, then run the `slurm` test as root: a
#                      sweep's `--sbatch` job array under a private single-host Slurm
set -euo pipefail
cd "$(dirname "$0")"
case "${1:-run}" in
  run | test | bench | sanitize | fuzz | browser | slurm) ;;
  *) echo "usage: ./build.sh [run|test|bench|sanitize|fuzz|browser|slurm]" >&2; exit 2 ;;
esac

packages=(g++ cmake make libsundials-dev libgsl-dev libeigen3-dev libnlopt-cxx-dev
          libtomlplusplus-dev libcli11-dev libgtest-dev libbenchmark-dev gnuplot-nox zlib1g-dev
          pybind11-dev python3-pybind11 python3-dev python3-pytest python3-numpy
          python3-matplotlib python3-nbclient python3-nbconvert python3-ipykernel)
# libFuzzer comes with clang's runtime; OpenMP under clang needs LLVM's.
[ "${1:-run}" = fuzz ] && packages+=(clang libclang-rt-14-dev libomp-dev)
# The SciPy comparison runs with the distribution's interpreter, the one that sees python3-scipy
# (a pyenv, conda or venv `python3` on PATH may not).
[ "${1:-run}" = bench ] && packages+=(python3-scipy)
# The suite's style check (label style) holds the tree to clang-format 14, Debian 12's.
[ "${1:-run}" = test ] && packages+=(clang-format)
# The lesson page's tests drive a real headless browser.
[ "${1:-run}" = browser ] && packages+=(chromium)
# The job-array test starts its own munged, slurmctld and slurmd.
[ "${1:-run}" = slurm ] && packages+=(slurm-wlm munge)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "build.sh: installing missing packages: ${missing[*]}"
  if [ "$(id -u)" -eq 0 ]; then sudo=(); elif command -v sudo >/dev/null; then sudo=(sudo); else
    echo "build.sh: not root and no sudo: install these first: ${missing[*]}" >&2; exit 1
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}"
fi

jobs=$(nproc)
if [ "${1:-run}" = sanitize ]; then
  # Optimised (the DEM tests would crawl at -O0) but with line numbers in the reports.
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIQUEFY_SANITIZE=ON \
        -DLIQUEFY_BUILD_TESTS=ON -DLIQUEFY_BUILD_BENCH=OFF >/dev/null
  cmake --build build-sanitize -j "$jobs"
  # Leaks, heap misuse and undefined behaviour all fail the test that caused them.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize -LE slow --output-on-failure -j "$jobs"
  exit
fi
if [ "${1:-run}" = fuzz ]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIQUEFY_FUZZ=ON \
        -DLIQUEFY_FUZZ_SECONDS="${LIQUEFY_FUZZ_SECONDS:-60}" -DLIQUEFY_BUILD_BENCH=OFF >/dev/null
  cmake --build build-fuzz -j "$jobs" --target fuzz_scene fuzz_trajectory fuzz_calibration
  ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-fuzz -L fuzz --output-on-failure
  exit
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIQUEFY_BUILD_TESTS=ON -DLIQUEFY_BUILD_BENCH=ON >/dev/null
cmake --build build -j "$jobs"

case "${1:-run}" in
  run)
    build/liquefy thresholds models/lab_experiment.toml
    build/liquefy sink models/lab_experiment.toml --out build/lab.csv --plot build/lab.png ;;
  test)
    ctest --test-dir build -LE slow --output-on-failure -j "$jobs" ;;
  browser)
    ctest --test-dir build -L browser --output-on-failure ;;
  slurm)
    # Slurm is installed now: a skip (not root, daemons that cannot start) is a failure here.
    LIQUEFY_SLURM_REQUIRED=1 ctest --test-dir build -L slurm --output-on-failure ;;
  bench)
    build/liquefy_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
    build/liquefy_dem_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
    # liquefy against SciPy's solve_ivp at equal accuracy (skipped, exit 77, without SciPy).
    /usr/bin/python3 tests/compare_scipy.py --build build || [ $? -eq 77 ] ;;
  *)
    echo "usage: ./build.sh [run|test|bench|sanitize|fuzz|browser|slurm]" >&2; exit 2 ;;
esac
