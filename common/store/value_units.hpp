#pragma once
// The unit contract of a stored "value" tensor: V is the discounted return of the skill's policy
// (paper Eq. 14) in the skill's own reward units, so consumers sum the values of different skills as
// they are (paper Eq. 8). The trainer states it in the metadata ("value_units": "reward"); readers of
// a "value" tensor check it, because a store written before V was kept in reward units holds
// normalised, differently scaled values that would silently mis-weight the skills.

#include <string>

#include "common/store/model_store.hpp"

namespace lsp::store {

inline constexpr const char* value_units_key = "value_units";
inline constexpr const char* value_units_reward = "reward";

/// Throws StoreError naming the skill when model.metadata does not say "value_units": "reward".
inline void require_reward_values(const Model& model) {
  const nlohmann::json& meta = model.metadata;
  if (meta.contains(value_units_key) && meta[value_units_key] == value_units_reward) return;
  throw StoreError("model '" + model.skill + "': metadata '" + value_units_key + "' is " +
                   (meta.contains(value_units_key) ? meta[value_units_key].dump() : std::string("missing")) + ", expected \"" +
                   value_units_reward + "\" (written by an older lsp-train whose V was normalised: train the skill again)");
}

}  // namespace lsp::store
