// Bracketed scalar root finding (GSL's Brent solver behind one file). Used for isostatic
// depths, initial depths from immersed fractions and closed-form event times.
#pragma once

#include <functional>

namespace liquefy {

// A root of f in [lo, hi]; f(lo) and f(hi) must differ in sign (or one be zero).
// Converges to |hi - lo| <= xtol_abs + xtol_rel |x|. Throws NumericalError otherwise.
// An exception thrown by f reaches the caller unchanged (never through GSL's C frames).
double find_root(const std::function<double(double)>& f, double lo, double hi, double xtol_abs,
                 double xtol_rel = 1e-14);

}  // namespace liquefy
