# Test executables, one per ctest label (DESIGN/STYLE: unit, physics, cli, slow).
# The default run (`ctest -LE slow`) must stay well under 10 minutes on 2 cores.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(liquefy_test_main STATIC test_main.cpp)
target_link_libraries(liquefy_test_main PUBLIC GTest::gtest GSL::gsl)

function(liquefy_test_suite name label)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${ARGN})
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE liquefy_io liquefy_test_main)
  # Helpers every suite shares (running the binary, temporary directories, JSON figures).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIQUEFY_BINARY_DIR="${PROJECT_BINARY_DIR}"
    LIQUEFY_BINARY="$<TARGET_FILE:liquefy>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT 3600 DISCOVERY_TIMEOUT 60)
endfunction()

liquefy_test_suite(unit_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
liquefy_test_suite(physics_tests physics ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
liquefy_test_suite(cli_tests cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_dependencies(cli_tests liquefy)
target_link_libraries(cli_tests PRIVATE liquefy_cli)  # InProcessCli: run_cli without a process
# The chart tests decode the PNGs they check (zlib: a dependency of gnuplot's own PNG writer).
find_package(ZLIB REQUIRED)
target_link_libraries(cli_tests PRIVATE ZLIB::ZLIB)
# Long DEM checks on the paper's scene: not in the default run (`ctest -L slow`).
liquefy_test_suite(slow_tests slow ${CMAKE_CURRENT_SOURCE_DIR}/slow/*.cpp)
add_dependencies(slow_tests liquefy)  # the kill tests run the binary
# sink --batch on a million rows (peak memory bounded): one ctest, labels load and slow, so the
# default run leaves it out (`ctest -L load` runs it).
add_executable(load_tests load/test_batch_load.cpp)
target_link_libraries(load_tests PRIVATE liquefy_test_main)
target_compile_definitions(load_tests PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LIQUEFY_BINARY="$<TARGET_FILE:liquefy>")
add_dependencies(load_tests liquefy)
add_test(NAME batch_load COMMAND load_tests)
set_tests_properties(batch_load PROPERTIES LABELS "load;slow" TIMEOUT 1800)

if(LIQUEFY_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(liquefy_bench bench/bench_sinking.cpp bench/bench_batch.cpp bench/bench_fit.cpp)
  target_link_libraries(liquefy_bench PRIVATE liquefy_io benchmark::benchmark
    SUNDIALS::cvodes_static SUNDIALS::nvecserial_static
    SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static GSL::gsl)
  target_compile_definitions(liquefy_bench PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(liquefy_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(liquefy_dem_bench bench/bench_dem.cpp)
  target_link_libraries(liquefy_dem_bench PRIVATE liquefy_io benchmark::benchmark GSL::gsl)
  target_compile_definitions(liquefy_dem_bench PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIQUEFY_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(liquefy_dem_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# libFuzzer targets (clang only: ./build.sh fuzz). Each runs as a ctest with label `fuzz` for
# a bounded time from the committed seeds (the bundled scenes, runs and calibrations, plus
# every crasher found, kept in fuzz/regressions/<target>/); new inputs go to the build tree.
if(LIQUEFY_FUZZ)
  set(LIQUEFY_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs under ctest")
  function(liquefy_fuzz_target name)
    add_executable(${name} fuzz/${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE liquefy_io GSL::gsl)  # GSL: the error handler, off
    set(corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${name})
    file(MAKE_DIRECTORY ${corpus})
    # A dictionary of the input's keywords, where the target has one.
    set(dict "")
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${name}.dict)
      set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${name}.dict)
    endif()
    add_test(NAME ${name} COMMAND ${name} -max_total_time=${LIQUEFY_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
             -max_len=16384 ${dict}
             -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-crash-${name}-
             ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name} ${ARGN})
    set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 1200)
  endfunction()
  liquefy_fuzz_target(fuzz_scene ${PROJECT_SOURCE_DIR}/models)
  liquefy_fuzz_target(fuzz_trajectory ${PROJECT_SOURCE_DIR}/fits/paper_dem/rigid_gel)
  liquefy_fuzz_target(fuzz_calibration ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/fuzz_calibration)
endif()

# The installed CMake package: `cmake --install` into a fresh prefix, then a consumer project
# (tests/package/) configured, built and run against it. Label `package`, in the default run.
set(package_flags "")
set(package_python "")
if(LIQUEFY_PYTHON)
  set(package_python ${Python3_EXECUTABLE})
endif()
if(LIQUEFY_SANITIZE)
  set(package_flags "-fsanitize=address,undefined")
endif()
add_test(NAME package_consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-test
  -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package -DSCENE=${PROJECT_SOURCE_DIR}/models/lab_experiment.toml
  "-DEXPECT=^gamma_hl 0\\.0228571 h_eq 0\\.0389119 version ${PROJECT_VERSION}$"
  -DCXX=${CMAKE_CXX_COMPILER} -DCXX_FLAGS=${package_flags} -DLINKER_FLAGS=${package_flags} -DPYTHON=${package_python}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)

# The Python module's pytest suite (tests/python/), with the interpreter the module was
# built for (/usr/bin/python3 by default). Skipped (exit 77) when the module was not built or
# pytest or numpy is missing; the runner says which.
if(Python3_Interpreter_FOUND)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run_tests.py
           ${PROJECT_BINARY_DIR}/python)
else()
  add_test(NAME python_module COMMAND sh -c "echo 'skipped: no Python 3 interpreter found'; exit 77")
endif()
set_tests_properties(python_module PROPERTIES LABELS python SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "LIQUEFY_BINARY=$<TARGET_FILE:liquefy>;LIQUEFY_SOURCE_DIR=${PROJECT_SOURCE_DIR};LIQUEFY_PYTHON_BUILT=$<BOOL:${LIQUEFY_PYTHON}>")

# The notebook fits/notebook/calibration.ipynb executed in a fresh kernel of the same
# interpreter (nbclient), so it cannot rot; skipped (exit 77) when nbclient, ipykernel or
# matplotlib is missing (Debian python3-nbclient python3-nbconvert python3-ipykernel).
if(Python3_Interpreter_FOUND)
  add_test(NAME python_notebook COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run_notebook.py
           ${PROJECT_BINARY_DIR}/python ${PROJECT_SOURCE_DIR}/fits/notebook/calibration.ipynb)
else()
  add_test(NAME python_notebook COMMAND sh -c "echo 'skipped: no Python 3 interpreter found'; exit 77")
endif()
set_tests_properties(python_notebook PROPERTIES LABELS python SKIP_RETURN_CODE 77 TIMEOUT 300
  ENVIRONMENT "LIQUEFY_PYTHON_BUILT=$<BOOL:${LIQUEFY_PYTHON}>")

# `liquefy lesson`'s page in a real headless browser (tests/browser/test_lesson.py): its
# JavaScript port of the physics held to `thresholds` and `sink --model linear` on 240 random
# scenes, a slider moved, a screenshot checked. Label `browser`; skipped (exit 77) without
# chromium, which `./build.sh browser` installs before running this label (CI runs it).
if(Python3_Interpreter_FOUND)
  add_test(NAME lesson_browser COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_lesson.py
           $<TARGET_FILE:liquefy> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lesson-browser)
else()
  add_test(NAME lesson_browser COMMAND sh -c "echo 'skipped: no Python 3 interpreter found'; exit 77")
endif()
set_tests_properties(lesson_browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600)

# `liquefy sweep --sbatch`'s job array under a real Slurm: a private single-host munged,
# slurmctld and slurmd (tests/slurm/single_host_slurm.sh) run a tiny sweep, one task cancelled
# and resubmitted. Labels slurm and slow, so the default run leaves it out; `./build.sh slurm`
# installs slurm-wlm and munge and runs `ctest -L slurm`. Skipped (exit 77) without them or root.
add_test(NAME slurm_job_array COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/single_host_slurm.sh
         $<TARGET_FILE:liquefy> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_job_array PROPERTIES LABELS "slurm;slow" SKIP_RETURN_CODE 77 TIMEOUT 900)

# The house style: every C++ file as clang-format 14 lays it out (.clang-format); skipped
# without that version.
add_test(NAME style_clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/style/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(style_clang_format PROPERTIES LABELS style SKIP_RETURN_CODE 77 TIMEOUT 300)
