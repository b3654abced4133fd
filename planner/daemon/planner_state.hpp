#pragma once
// What lsp-plannerd serves: the skill models of the store and the PDDL domains, loaded and validated
// together into one immutable snapshot that `reload` replaces whole.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/store/model_store.hpp"
#include "planner/pddl/domain.hpp"
#include "planner/pddl/task.hpp"
#include "planner/core/service.hpp"

namespace lsp::planner {

struct PlannerStateOptions {
  /// Directory of `<skill>.h5` model files; must exist, may be empty.
  std::filesystem::path store_dir;
  /// Directory of domains, one sub-directory each with `domain.pddl` and optionally `problem.pddl`;
  /// must exist, may be empty.
  std::filesystem::path domains_dir;
  /// true: a file that fails to load is skipped and reported; false: it fails the whole load.
  bool allow_partial = false;
  /// Relative accuracy the planner's copy of each value function is rounded to, [0, 1); 0 = as stored
  /// (planner/core/value_rounding.hpp).
  double value_round = 1e-3;
  /// Optimiser name -> config overrides for every plan (PlanService::optimizer_options).
  nlohmann::json optimizer_options = nlohmann::json::object();
};

struct LoadedSkill {
  std::string name;
  std::filesystem::path file;
  lsp::store::Model model;
  /// What `skills` reports: name, file, metadata (configs, metrics, spaces) and tensor shapes.
  nlohmann::json summary;
};

struct LoadedDomain {
  std::string name;
  std::filesystem::path dir;
  lsp::planner::pddl::Domain domain;
  /// Grounded domain + problem, when the domain has a problem.pddl.
  std::shared_ptr<const lsp::planner::pddl::Task> task;
  /// What `domains` reports: requirements, types, predicates, actions, ground operators, init.
  nlohmann::json summary;
};

struct PlannerState {
  PlannerStateOptions options;
  std::vector<LoadedSkill> skills;    ///< sorted by name
  std::vector<LoadedDomain> domains;  ///< sorted by name
  /// "file: reason" for each file skipped under allow_partial, and "domain 'd': ..." for each domain
  /// whose skills are not all in the store.
  std::vector<std::string> skipped;
  /// The domains that cannot be planned in because a skill has no model (sorted).
  std::vector<std::string> unplannable;
  std::chrono::system_clock::time_point loaded_at{};
  /// 1 for the state loaded at start, +1 per successful reload.
  std::uint64_t generation = 0;
  /// The domains that have a geometry.json and the skill library, for `plan` and `verify`.
  std::shared_ptr<const PlanService> plan_service;

  /// nullptr if absent.
  const LoadedSkill* find_skill(const std::string& name) const;
  const LoadedDomain* find_domain(const std::string& name) const;
};

/// Loads and validates every model and domain. Throws std::invalid_argument if a directory does not
/// exist, and std::runtime_error listing every file that failed (naming it and why) unless
/// options.allow_partial.
std::shared_ptr<const PlannerState> load_planner_state(const PlannerStateOptions& options, std::uint64_t generation);

/// Refuses (std::runtime_error naming the domains and the missing files) a reload that would make a
/// domain unplannable that `current` can plan in, unless next.options.allow_partial.
void check_reload(const PlannerState& current, const PlannerState& next);

/// {"generation", "skills": count, "domains": count, "skipped": [...]}: the reply to `reload`.
nlohmann::json load_summary(const PlannerState& state);

}  // namespace lsp::planner
