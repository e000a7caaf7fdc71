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

function(liquefy_module name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(liquefy_${name} STATIC ${sources})
  target_include_directories(liquefy_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(liquefy_${name} PUBLIC LIQUEFY_VERSION="${PROJECT_VERSION}")
endfunction()

liquefy_module(core)

liquefy_module(physics)
target_link_libraries(liquefy_core PRIVATE GSL::gsl)
target_link_libraries(liquefy_physics PUBLIC liquefy_core)

# Ground motions (records, baseline correction, intensity measures): pure, like physics.
liquefy_module(motion)
target_link_libraries(liquefy_motion PUBLIC liquefy_physics)

liquefy_module(sinking)
target_link_libraries(liquefy_sinking PUBLIC liquefy_physics PRIVATE
  SUNDIALS::cvode_static SUNDIALS::arkode_static SUNDIALS::nvecserial_static
  SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static GSL::gsl)

liquefy_module(analysis)
target_link_libraries(liquefy_analysis PUBLIC liquefy_physics PRIVATE GSL::gsl)

# The DEM engine depends on physics only (not on sinking or fit).
liquefy_module(dem)
target_link_libraries(liquefy_dem PUBLIC liquefy_physics PRIVATE OpenMP::OpenMP_CXX)
# sqrt without the errno branch in the contact loop (its argument is never negative).
target_compile_options(liquefy_dem PRIVATE -fno-math-errno)

# The drag calibration uses the sinking models and the trajectory analysis; NLopt stays
# behind its one backend file and Eigen behind the uncertainty estimate (both private).
liquefy_module(fit)
target_link_libraries(liquefy_fit PUBLIC liquefy_sinking liquefy_analysis PRIVATE NLopt::nlopt Eigen3::Eigen)

liquefy_module(io)
target_link_libraries(liquefy_io PUBLIC liquefy_sinking liquefy_dem liquefy_analysis liquefy_fit liquefy_motion
  PRIVATE tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(liquefy ${cli_sources})
target_link_libraries(liquefy PRIVATE liquefy_io CLI11::CLI11 GSL::gsl)
set_target_properties(liquefy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(LIQUEFY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
