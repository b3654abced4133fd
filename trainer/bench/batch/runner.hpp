#pragma once
// The batch runner: a list of jobs, run by N local worker processes (or one per MPI rank), each
// finished job's row appended to the results file at once; jobs already in the file are skipped, so
// the same command continues an interrupted batch. Generic: what a job does is the executor's
// business (a name -> function registry), the runner knows ids, dependencies and rows.

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "trainer/bench/batch/results_file.hpp"

namespace lsp::trainer::batch {

struct Job {
  /// Unique within the batch; also the name of its folder (letters, digits, '-', '_', '.').
  std::string id;
  /// The executor that runs it (see register_executor).
  std::string executor;
  /// What the executor needs; completed by Batch::prepare once the dependencies are finished.
  nlohmann::json spec = nlohmann::json::object();
  /// Jobs that must be finished first.
  std::vector<std::string> after;
  /// Expected duration, s, for the ETA (<= 0: unknown, the mean of the finished jobs is used).
  double expected_seconds = 0.0;
  /// One line for the progress log.
  std::string label;
};

/// Runs one job in the current process: spec, the job's own folder (created, empty or holding a
/// previous attempt) and the results folder; returns the row (the runner sets "id").
using Executor = std::function<Row(const nlohmann::json& spec, const std::filesystem::path& job_dir, const std::filesystem::path& results_dir)>;

/// Registers an executor under a name (once per name; a second registration replaces the first).
void register_executor(const std::string& name, Executor executor);
/// Runs the named executor on a spec (what a worker does). Throws std::invalid_argument for an
/// unknown name, listing the registered ones.
Row run_executor(const std::string& name, const nlohmann::json& spec, const std::filesystem::path& job_dir,
                 const std::filesystem::path& results_dir);

struct BatchConfig {
  /// The results folder: results.csv, jobs/<id>/ (created when missing).
  std::filesystem::path dir;
  /// Columns of results.csv ("id" first).
  std::vector<std::string> columns;
  /// Local worker processes; [1, 256]. Ignored under mpirun (one job per rank but rank 0).
  int jobs = 1;
  /// This program and the arguments that make it run one job: `argv0 worker_args... --job-spec FILE`
  /// (see run_worker_main).
  std::string program;
  std::vector<std::string> worker_args;
  /// Called before a job is started, with the rows of its finished dependencies, to complete its
  /// spec (e.g. a budget that is another job's measured time). Optional.
  std::function<void(Job&, const std::vector<const Row*>& dependencies)> prepare;
};

struct BatchSummary {
  int total = 0;
  /// Finished before this run (skipped).
  int skipped = 0;
  /// Finished in this run.
  int finished = 0;
  /// Failed in this run (their error is in the log; they have no row and run again next time).
  int failed = 0;
  double seconds = 0.0;
};

/// Runs every job without a row in DIR/results.csv, in list order as far as dependencies allow.
/// One progress line per finished job (elapsed, ETA). A job whose dependency failed is not run.
/// Under mpirun (size > 1) rank 0 hands jobs to ranks 1..size-1 and alone writes the results; other
/// ranks must call run_mpi_worker instead. Throws std::invalid_argument on duplicate ids, unknown
/// dependencies or a dependency cycle.
BatchSummary run_batch(const BatchConfig& config, std::vector<Job> jobs);

/// The worker side of one local job: reads the job file (JSON: executor, spec, dir, results_dir),
/// runs it, writes DIR/result.json atomically. Returns the process exit code (0 ok, 1 failed).
int run_worker_main(const std::filesystem::path& job_file);

/// True when this process was started by mpirun / an MPI launcher with more than one rank and the
/// program was built with MPI.
bool under_mpi();
/// MPI rank of this process (0 without MPI).
int mpi_rank();
/// The loop of ranks > 0: receive a job, run it, send its row, until rank 0 says stop.
void run_mpi_worker();
/// Finalises MPI if it was initialised (call once before exit).
void finish_mpi();

}  // namespace lsp::trainer::batch
