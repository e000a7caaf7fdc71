// Physical constants and small unit helpers. SI units everywhere in liquefy.
#pragma once

#include <cstdio>
#include <string>

namespace liquefy {

// m/s^2. The paper uses g = 9.81; so do we, so that its numbers reproduce exactly.
inline constexpr double standard_gravity = 9.81;
inline constexpr double pi = 3.14159265358979323846;
inline constexpr double ln2 = 0.69314718055994530942;

// A number as text with `digits` significant digits ("%.6g"); the one formatter used for
// human-readable reports so every command prints numbers alike.
inline std::string fmt(double x, int digits = 6) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace liquefy
