#pragma once
// π, once for the whole project, and angles compared across the wrap.

#include <cmath>

namespace lsp {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kHalfPi = 0.5 * kPi;

/// The angle equal to `a` modulo 2π nearest to `ref` (within π of it).
inline double unwrap_near(double a, double ref) { return ref + std::remainder(a - ref, 2.0 * kPi); }

}  // namespace lsp
