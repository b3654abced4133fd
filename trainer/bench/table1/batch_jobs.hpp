#pragma once
// The Table I batch as runner jobs: skill x method x budget x seed, plus one reference job per skill
// and TTPI profile (ground-truth returns at the evaluation pairs), the columns of its results file,
// how a job's budget is completed from the TTPI row it waits for, and the executors that run them.

#include <cstdint>
#include <string>
#include <vector>

#include "trainer/bench/batch/runner.hpp"

namespace lsp::trainer::table1 {

struct BatchRequest {
  std::vector<std::string> skills;
  std::vector<std::string> methods;
  std::vector<std::string> budgets;
  /// Seeds 1..seeds.
  int seeds = 3;
  /// Evaluation: starts, pairs and their seed (the same for every method and seed).
  int starts = 1000;
  int pairs = 1000;
  std::uint64_t eval_seed = 1;
  /// Learning-curve points: starts and pairs per point (their own seed), SAC/PPO checkpoints.
  int curve_starts = 100;
  int curve_pairs = 100;
  int checkpoints = 20;
  /// Horizon of the reference (ground-truth) returns, steps.
  int reference_horizon = 1000;
  /// Threads of each job (OpenMP and libtorch).
  int threads = 1;
  /// Budget clock: "wall" or "cpu" (the job process's CPU time).
  std::string clock = "wall";
  /// TTPI models from this store when their profile and seed match the job (else trained in the job).
  std::string store;
};

/// Columns of results.csv.
std::vector<std::string> result_columns();

/// Every job of the request, in the order they should run: per budget, TTPI first (SAC/PPO
/// equal-time budgets wait for it), then the reference, then SAC/PPO; jobs of skills with the same
/// dynamics as an earlier one (place after pick) copy that one's rows. Throws std::invalid_argument
/// on an unknown skill, method or budget.
std::vector<batch::Job> make_jobs(const BatchRequest& request);

/// Completes a job's budget from the rows it waits for (BatchConfig::prepare).
void prepare_job(batch::Job& job, const std::vector<const batch::Row*>& dependencies);

/// Registers the executors "table1-ttpi", "table1-rl", "table1-reference", "table1-share".
void register_executors();

/// The id of a job ("<budget>-<skill>-<method>-s<seed>", TTPI jobs by their profile).
std::string job_id(const std::string& budget_or_profile, const std::string& skill, const std::string& method, int seed);
/// The id of the reference job of a skill for a TTPI profile.
std::string reference_id(const std::string& ttpi_profile, const std::string& skill);

}  // namespace lsp::trainer::table1
