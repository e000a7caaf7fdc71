# liquefy: drained soil liquefaction under earthquake shaking (C++20, SI units).
# One library target per module, so the link graph enforces the dependency DAG of
# the design: cli -> io -> {fit -> {sinking, analysis}, dem, motion} -> physics -> core.
cmake_minimum_required(VERSION 3.25)
project(liquefy VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LIQUEFY_BUILD_TESTS "Build the test suite" ON)
option(LIQUEFY_BUILD_BENCH "Build the Google Benchmark target" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer over liquefy and its tests (./build.sh
# sanitize): any report aborts the test that caused it.
option(LIQUEFY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets for the readers (clang; ./build.sh fuzz): implies the sanitizers.
option(LIQUEFY_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(LIQUEFY_FUZZ)
  set(LIQUEFY_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(LIQUEFY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(SUNDIALS 6.4 REQUIRED)
find_package(GSL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
# The fitter: NLopt's optimizers (Debian libnlopt-cxx-dev) and Eigen for the Gauss-Newton errors.
find_package(NLopt REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
# GCC 12 reports false -Wrestrict positives inside libstdc++ for string concatenation
# (GCC bug 105651); they are not in liquefy code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# The distribution's interpreter, /usr/bin/python3, where it exists: the python3 on PATH may
# be a pyenv or venv one that cannot see Debian's pybind11, numpy and pytest.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the module and its tests")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
set(liquefy_python_default OFF)
if(pybind11_FOUND AND Python3_FOUND AND NOT LIQUEFY_SANITIZE)
  set(liquefy_python_default ON)
endif()
option(LIQUEFY_PYTHON "Build the Python module (pybind11; Debian pybind11-dev python3-pybind11)" ${liquefy_python_default})

include(GNUInstallDirs)
set(LIQUEFY_MODULES "")
function(liquefy_module name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(liquefy_${name} STATIC ${sources})
  # Installed as liquefy::${name} (find_package(liquefy)); the same name in this build.
  add_library(liquefy::${name} ALIAS liquefy_${name})
  set_target_properties(liquefy_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(liquefy_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_definitions(liquefy_${name} PUBLIC LIQUEFY_VERSION="${PROJECT_VERSION}")
  # The Python module links the static libraries into a shared object, so they are then
  # position-independent code; -fno-semantic-interposition keeps GCC inlining and calling
  # within a library as it does without -fPIC.
  if(LIQUEFY_PYTHON)
    set_target_properties(liquefy_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(liquefy_${name} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
  endif()
  set(LIQUEFY_MODULES ${LIQUEFY_MODULES} liquefy_${name} PARENT_SCOPE)
endfunction()

liquefy_module(core)

liquefy_module(physics)
target_link_libraries(liquefy_core PRIVATE GSL::gsl)
target_link_libraries(liquefy_physics PUBLIC liquefy_core)

# Ground motions (records, baseline correction, intensity measures): pure, like physics.
liquefy_module(motion)
target_link_libraries(liquefy_motion PUBLIC liquefy_physics)

liquefy_module(sinking)
# CVODES, not CVODE: the fit's forward sensitivities need it, and it is CVODE with sensitivities
# (the same CVode* functions), so one of the two may be linked: both would define CVode*.
target_link_libraries(liquefy_sinking PUBLIC liquefy_physics PRIVATE
  SUNDIALS::cvodes_static SUNDIALS::arkode_static SUNDIALS::nvecserial_static
  SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static GSL::gsl)

liquefy_module(analysis)
target_link_libraries(liquefy_analysis PUBLIC liquefy_physics PRIVATE GSL::gsl)

# The DEM engine depends on physics only (not on sinking or fit).
liquefy_module(dem)
target_link_libraries(liquefy_dem PUBLIC liquefy_physics PRIVATE OpenMP::OpenMP_CXX)
# sqrt without the errno branch in the contact loop (its argument is never negative); no FMA
# contraction, so the step's AVX2 clone gives the baseline's bits (src/dem/engine.cpp).
target_compile_options(liquefy_dem PRIVATE -fno-math-errno -ffp-contract=off)

# The drag calibration uses the sinking models and the trajectory analysis; NLopt, GSL's
# least squares and CVODES' sensitivities each stay behind one backend file, Eigen behind the
# uncertainty estimate (all private).
liquefy_module(fit)
target_link_libraries(liquefy_fit PUBLIC liquefy_sinking liquefy_analysis liquefy_motion PRIVATE OpenMP::OpenMP_CXX NLopt::nlopt Eigen3::Eigen
  SUNDIALS::cvodes_static SUNDIALS::nvecserial_static SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static
  GSL::gsl)

liquefy_module(io)
target_link_libraries(liquefy_io PUBLIC liquefy_sinking liquefy_dem liquefy_analysis liquefy_fit liquefy_motion
  PRIVATE tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX)

# The umbrella target liquefy::liquefy: every module (io links them all).
add_library(liquefy_liquefy INTERFACE)
add_library(liquefy::liquefy ALIAS liquefy_liquefy)
set_target_properties(liquefy_liquefy PROPERTIES EXPORT_NAME liquefy)
target_link_libraries(liquefy_liquefy INTERFACE ${LIQUEFY_MODULES})

# `liquefy --version`: the version, the git commit at configure time ("unknown" without git)
# and the build type, in a generated header only main.cpp includes (a new commit recompiles
# that one file).
set(LIQUEFY_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE commit_rc ERROR_QUIET)
  if(commit_rc EQUAL 0 AND commit)
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE dirty ERROR_QUIET)
    set(LIQUEFY_GIT_COMMIT ${commit})
    if(dirty)
      string(APPEND LIQUEFY_GIT_COMMIT "-dirty")
    endif()
  endif()
endif()
set(LIQUEFY_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
configure_file(src/cmake/build_info.hpp.in ${CMAKE_BINARY_DIR}/generated/liquefy_build_info.hpp @ONLY)

# The command line is a library (run_cli, src/cli/app.hpp) with a thin main, so that tests run
# commands in-process; the real-binary tests keep exit codes and signals honest.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp)
add_library(liquefy_cli STATIC ${cli_sources})
target_link_libraries(liquefy_cli PUBLIC liquefy_io CLI11::CLI11 GSL::gsl)
target_include_directories(liquefy_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli ${CMAKE_BINARY_DIR}/generated)
add_executable(liquefy src/cli/main.cpp)
target_link_libraries(liquefy PRIVATE liquefy_cli)
# `liquefy lesson`'s page template (src/cli/lesson_page.html) as a string constant in a generated
# header, regenerated when the page changes.
set(lesson_page_hpp ${CMAKE_BINARY_DIR}/generated/lesson_page.hpp)
add_custom_command(OUTPUT ${lesson_page_hpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/cli/lesson_page.html -DOUT=${lesson_page_hpp}
          -DNAME=lesson_page_template -P ${CMAKE_CURRENT_SOURCE_DIR}/src/cmake/embed_text.cmake
  DEPENDS src/cli/lesson_page.html src/cmake/embed_text.cmake VERBATIM)
target_sources(liquefy_cli PRIVATE ${lesson_page_hpp})
set_target_properties(liquefy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# `cmake --install build [--prefix P]`: the program, the static module libraries, the
# headers and a CMake package: find_package(liquefy) then link liquefy::liquefy (or one
# module, liquefy::core ...). The libraries are static, so liquefyConfig.cmake finds
# their private dependencies too (src/cmake/liquefyConfig.cmake.in).
include(CMakePackageConfigHelpers)
set(LIQUEFY_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/liquefy)
install(TARGETS liquefy RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${LIQUEFY_MODULES} liquefy_liquefy EXPORT liquefyTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/liquefy DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT liquefyTargets NAMESPACE liquefy:: DESTINATION ${LIQUEFY_CMAKE_DIR})
configure_package_config_file(src/cmake/liquefyConfig.cmake.in ${CMAKE_BINARY_DIR}/liquefyConfig.cmake
                              INSTALL_DESTINATION ${LIQUEFY_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/liquefyConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/liquefyConfig.cmake ${CMAKE_BINARY_DIR}/liquefyConfigVersion.cmake
        DESTINATION ${LIQUEFY_CMAKE_DIR})

# The Python module `liquefy` (src/python/liquefy_module.cpp), built into build/python/ and
# installed into lib/python3.X/dist-packages under the prefix (on sys.path of Debian's
# python3 for the default prefix /usr/local).
if(LIQUEFY_PYTHON)
  if(NOT pybind11_FOUND OR NOT Python3_FOUND)
    message(FATAL_ERROR "LIQUEFY_PYTHON needs pybind11 and Python 3 headers (Debian: pybind11-dev python3-pybind11 python3-dev)")
  endif()
  # NO_EXTRAS: no link-time optimisation of the module (the libraries are not LTO objects).
  pybind11_add_module(liquefy_python NO_EXTRAS src/python/liquefy_module.cpp)
  target_link_libraries(liquefy_python PRIVATE liquefy_io GSL::gsl)
  set_target_properties(liquefy_python PROPERTIES OUTPUT_NAME liquefy
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  set(LIQUEFY_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "where cmake --install puts the Python module, relative to the prefix")
  install(TARGETS liquefy_python LIBRARY DESTINATION ${LIQUEFY_PYTHON_INSTALL_DIR})
  message(STATUS "liquefy: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")
else()
  if(LIQUEFY_SANITIZE)
    message(STATUS "liquefy: no Python module (LIQUEFY_PYTHON=OFF: sanitized libraries cannot load into python3)")
  else()
    message(STATUS "liquefy: no Python module (LIQUEFY_PYTHON=OFF; needs pybind11-dev python3-pybind11 python3-dev)")
  endif()
endif()

if(LIQUEFY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
