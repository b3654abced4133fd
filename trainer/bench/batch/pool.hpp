#pragma once
// Internal to the batch runner: where jobs run. A pool has a number of slots, starts a job in a free
// one and reports finished jobs. Local processes (local_pool.cpp) or MPI ranks (mpi_pool.cpp).

#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "trainer/bench/batch/results_file.hpp"

namespace lsp::trainer::batch::detail {

/// What a worker is given: {"id", "executor", "spec", "dir" (the job folder), "results_dir"}.
using Ticket = nlohmann::json;

struct Finished {
  std::string id;
  bool ok = false;
  Row row;
  /// Why it failed (ok == false).
  std::string error;
};

class Pool {
 public:
  virtual ~Pool() = default;
  virtual int slots() const = 0;
  /// Starts the job in a free slot (the caller keeps at most slots() jobs in flight).
  virtual void start(const Ticket& ticket) = 0;
  /// Blocks until a started job ends.
  virtual Finished wait() = 0;
};

/// `jobs` child processes of `program worker_args... --job-spec DIR/job.json`, killed with this
/// process (PR_SET_PDEATHSIG), output in DIR/log.txt, row read from DIR/result.json.
std::unique_ptr<Pool> make_local_pool(int jobs, const std::string& program, const std::vector<std::string>& worker_args);
/// One slot per MPI rank but 0 (requires under_mpi()).
std::unique_ptr<Pool> make_mpi_pool();

/// Runs a ticket in this process; the row with its id, or the error. What every worker calls.
Finished run_ticket(const Ticket& ticket);
/// DIR/result.json of a ticket: {"id", "spec", "row"}, written by rename (complete or absent).
void write_result(const Ticket& ticket, const Row& row);

}  // namespace lsp::trainer::batch::detail
