#pragma once
// Relative tolerance comparisons. doctest::Approx defaults to scale 1, which turns epsilon into
// an *absolute* tolerance for values much smaller than 1 (every SI quantity of a 1 mm grain):
// always use rel() for physics values.
#include <doctest/doctest.h>

namespace rheodem_test {
inline doctest::Approx rel(double value, double epsilon) { return doctest::Approx(value).epsilon(epsilon).scale(0.0); }
}  // namespace rheodem_test
