#pragma once
// The planner's copy of a skill's value function, SVD-rounded to a stated relative accuracy. CEM-MD
// evaluates V about 10^4 times per skeleton, at a cost that grows with the square of the TT ranks; the
// ranks TT-cross leaves are set by its own accuracy and the noise of the Bellman backups, not by what
// V needs, so rounding at an accuracy finer than V's own (its policy evaluation stops at 1 % of V's
// range) costs the plan nothing and makes every evaluation cheaper. The store keeps the full V.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/store/model_store.hpp"

namespace lsp::planner {

struct ValueRounding {
  /// Relative accuracy asked: ||V_rounded - V||_F <= rel_tol ||V||_F over the grid (0: not rounded).
  double rel_tol = 0.0;
  std::vector<int> ranks_before, ranks_after;
  /// max |V_rounded - V| over `probes` uniformly random states of the box, as a fraction of V's range
  /// there (what the Frobenius bound does not say).
  double max_error_fraction = 0.0;
  /// max - min of the stored V at the probes (the fraction's denominator).
  double range = 0.0;
  int probes = 0;
};

/// Rounds model's "value" tensor in place (rel_tol in [0, 1); 0 leaves it as stored) and measures the
/// change at `probes` random states drawn with `seed`. Throws std::invalid_argument for rel_tol out of
/// range and StoreError when the model has no "value".
ValueRounding round_value(store::Model& model, double rel_tol, int probes = 2000, std::uint64_t seed = 1);

nlohmann::json to_json(const ValueRounding& r);

}  // namespace lsp::planner
