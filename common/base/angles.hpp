#pragma once
// π, once for the whole project.

namespace lsp {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kHalfPi = 0.5 * kPi;

}  // namespace lsp
