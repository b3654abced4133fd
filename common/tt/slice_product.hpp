#pragma once
// Row vector times one TT core slice stored row-major: the inner step of every TT evaluation walk.
// Written as axpys over rows so that they vectorise at the small ranks value functions have, where
// Eigen's dynamic-size vector-matrix product costs more in dispatch than in arithmetic.

#include <Eigen/Core>

namespace lsp::tt {

/// out = v * S for a row vector v (r0) and a row-major slice S (r0 x r1). out must not alias v.
inline void times_slice(const double* v, const double* s, int r0, int r1, double* out) {
  for (int b = 0; b < r1; ++b) out[b] = v[0] * s[b];
  for (int a = 1; a < r0; ++a) {
    const double va = v[a];
    const double* row = s + static_cast<Eigen::Index>(a) * r1;
    for (int b = 0; b < r1; ++b) out[b] += va * row[b];
  }
}

/// out = v * ((1 - w) S_lo + w S_hi), without forming the mixed slice. out must not alias v.
inline void times_mixed_slice(const double* v, const double* lo, const double* hi, double w, int r0, int r1, double* out) {
  const double wl = 1.0 - w;
  for (int b = 0; b < r1; ++b) out[b] = wl * v[0] * lo[b] + w * v[0] * hi[b];
  for (int a = 1; a < r0; ++a) {
    const double vl = wl * v[a], vh = w * v[a];
    const Eigen::Index off = static_cast<Eigen::Index>(a) * r1;
    for (int b = 0; b < r1; ++b) out[b] += vl * lo[off + b] + vh * hi[off + b];
  }
}

}  // namespace lsp::tt
