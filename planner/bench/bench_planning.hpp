#pragma once
// What the planning benchmarks (optimizers, planners, daemon) share: the default store and domain
// locations, a store that has every skill the domains need (trained on the spot when missing), and
// the skeleton spelling of the tables (random targets: benchmark_data.hpp).

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "planner/core/planner.hpp"

namespace lsp::planner::bench {

/// The paper's three domains, in table order.
const std::vector<std::string>& domain_names();
/// Source-tree defaults: models/store and models/domains.
std::filesystem::path default_store_dir();
std::filesystem::path default_domains_dir();

/// Makes sure `dir` holds a model of every skill in `skills`: the missing ones are trained by lsp-train with
/// the TTPI profile `profile` (quick, paper, tiny) and `seed` into dir (created if needed), which takes
/// minutes for quick. Returns the skills that were trained. Throws std::runtime_error naming the
/// directory when it cannot be created or a training run did not save its model.
std::vector<std::string> ensure_store(const std::filesystem::path& dir, const std::vector<std::string>& skills,
                                      const std::string& profile, std::uint64_t seed);

/// Every skill the given domains need (sorted, unique).
std::vector<std::string> skills_for(const std::vector<planner::PlanningDomain>& domains);

/// The skeleton written as its lifted actions joined by '-', e.g. "push_wall-pivot-pull_center".
std::string join_actions(const std::vector<std::string>& actions);

}  // namespace lsp::planner::bench
