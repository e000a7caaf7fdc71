// Load: `sink --batch` on a million rows finishes with correct results and bounded memory.
// Label `load` (and `slow`, so the default `ctest -LE slow` leaves it out): ctest -L load.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "../support/run_binary.hpp"

using liquefy::test::run_liquefy;
using liquefy::test::TempDir;

// 1e6 rows of 4 columns (~30 MB in, ~110 MB out). The batch holds one 64k-row chunk of input
// and output (~10 MB) plus the program (~10 MB); reading or writing the whole file at once
// would need over 140 MB. 64 MiB of peak RSS separates the two.
TEST(BatchLoad, AMillionRowsInBoundedMemory) {
  TempDir d("batch_load");
  const int n = 1000000;
  {
    std::ofstream f(d / "sites.csv");
    f << "shaking.amplitude_m,shaking.frequency_Hz,intruder.density_kg_m3,medium.friction\n";
    for (int i = 0; i < n; ++i)
      f << 0.005 + 0.06 * (i % 1000) / 1000.0 << "," << 0.8 + (i % 7) * 0.3 << "," << 250 + i % 300 << ","
        << 0.55 + (i % 13) * 0.01 << "\n";
  }
  const auto r = run_liquefy("sink models/footing_on_sand.toml --batch " + d / "sites.csv" + " --out " + d / "out.csv" +
                             " --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);  // the largest child's peak, liquefy's (the shell is smaller)
  const double peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;
  std::cout << "peak RSS of sink --batch on 1e6 rows: " << peak_mib << " MiB\n";
  EXPECT_LT(peak_mib, 64.0);
  // Correct results, in order: every row's Gamma from its own amplitude and frequency.
  std::ifstream in(d / "out.csv");
  std::string line;
  long rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("line,", 0) == 0) continue;
    const int i = static_cast<int>(rows++);
    if (i % 997 != 0) continue;
    std::istringstream row(line);
    std::string line_no, regime, gamma;
    std::getline(row, line_no, ',');
    std::getline(row, regime, ',');
    std::getline(row, gamma, ',');
    ASSERT_EQ(line_no, std::to_string(i + 2));
    std::ostringstream a, f;
    a << 0.005 + 0.06 * (i % 1000) / 1000.0;
    f << 0.8 + (i % 7) * 0.3;
    const double w = 2.0 * 3.14159265358979323846 * std::stod(f.str());
    ASSERT_NEAR(std::stod(gamma), std::stod(a.str()) * w * w / 9.81, 1e-12 * std::stod(gamma)) << line;
  }
  EXPECT_EQ(rows, n);
}
