// `lsp-bench skills` (paper Table I) as a resumable batch: per skill, method (TTPI, SAC, PPO), budget
// and seed one job; every method is evaluated by trainer::evaluate with one EvalConfig (the same
// starts, pairs and horizon); finished jobs are rows of DIR/results.csv, re-running continues.
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/skills/skill.hpp"
#include "trainer/bench/batch/runner.hpp"
#include "trainer/bench/commands.hpp"
#include "trainer/bench/table1/batch_jobs.hpp"
#include "trainer/bench/table1/budgets.hpp"
#include "trainer/bench/table1/report.hpp"

namespace lsp::trainer {
namespace {

struct SkillsCli {
  table1::BatchRequest req;
  std::string out = "skills-batch";
  int jobs = 1;
  std::string csv, svg, svg_dir, job_spec;
  bool report_only = false;
};

std::string self_exe() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) throw std::runtime_error("cannot resolve /proc/self/exe (needed to start worker processes)");
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

void run(const SkillsCli& cli) {
  table1::register_executors();
  if (!cli.job_spec.empty()) {
    // A worker process started by the runner: one job, then exit with its status.
    const int code = batch::run_worker_main(cli.job_spec);
    spdlog::default_logger()->flush();
    std::exit(code);
  }
  if (batch::under_mpi() && batch::mpi_rank() > 0) {
    batch::run_mpi_worker();
    batch::finish_mpi();
    return;
  }
  const std::filesystem::path dir = cli.out;
  if (!cli.report_only) {
    batch::BatchConfig bc;
    bc.dir = dir;
    bc.columns = table1::result_columns();
    bc.jobs = cli.jobs;
    bc.program = self_exe();
    // Workers log at this process's level (spdlog calls "warn" "warning"; --log-level takes "warn").
    const auto sv = spdlog::level::to_string_view(spdlog::get_level());
    const std::string level(sv.data(), sv.size());
    bc.worker_args = {"--log-level", level == "warning" ? "warn" : level, "skills"};
    bc.prepare = table1::prepare_job;
    const batch::BatchSummary s = batch::run_batch(bc, table1::make_jobs(cli.req));
    if (s.failed > 0) spdlog::error("{} jobs failed; their logs are in {}/jobs/<id>/log.txt; run the same command again to retry them", s.failed, dir.string());
  }
  table1::report(cli.req, dir, {cli.csv, cli.svg, cli.svg_dir}, std::cout);
  batch::finish_mpi();
}

}  // namespace

void add_skills_bench(CLI::App& app) {
  auto cli = std::make_shared<SkillsCli>();
  cli->req.skills = skills::skill_names();  // the library, in registry order
  cli->req.methods = {"ttpi", "sac", "ppo"};
  cli->req.budgets = {"quick"};
  CLI::App* sub = app.add_subcommand(
      "skills",
      "Table I as a resumable batch: per skill, method (TTPI, SAC, PPO), budget and seed one job; success rate over random starts, value "
      "prediction over random state pairs (against each policy's own returns and against reference returns), training time and "
      "transitions, learning curves. Each finished job is one row of OUT/results.csv at once; the same command continues an interrupted "
      "batch. Under mpirun, rank 0 hands one job at a time to every other rank and writes the results");
  std::string budget_help = "budgets, one table each:";
  for (const auto& b : table1::budgets()) budget_help += " " + b.name + " (" + b.help + ");";
  sub->add_option("--budget", cli->req.budgets, budget_help + " (default: quick)")->check(CLI::IsMember({"quick", "equal-time", "10x", "paper", "tiny"}));
  sub->add_option("--seeds", cli->req.seeds, "seeds 1..N of every method's training, [1, 1000] (default: 3)")->check(CLI::Range(1, 1000));
  sub->add_option("--skills", cli->req.skills, "skills; a skill with the same dynamics as an earlier one (place after pick) copies its rows (default: all five)")
      ->check(CLI::IsMember(skills::skill_names()));
  sub->add_option("--methods", cli->req.methods, "methods: ttpi, sac, ppo (default: all three)")->check(CLI::IsMember({"ttpi", "sac", "ppo"}));
  sub->add_option("--out", cli->out, "results folder: results.csv, jobs/<id>/ (models, curves, logs) (default: skills-batch)");
  sub->add_option("--jobs", cli->jobs, "jobs run in parallel as worker processes, [1, 256]; ignored under mpirun (default: 1)")->check(CLI::Range(1, 256));
  sub->add_option("--store", cli->req.store,
                  "TTPI rows from this store's models when their profile and seed match (wall-clock training time from their metadata); "
                  "else TTPI is trained in the job (default: none)");
  sub->add_option("--starts", cli->req.starts, "random starts of the whole state box for the success rate, [0, 1e7] (default: 1000, as the paper)")
      ->check(CLI::Range(0, 10000000));
  sub->add_option("--pairs", cli->req.pairs, "random state pairs of the whole box for the value prediction, [1, 1e7] (default: 1000, as the paper)")
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--seed", cli->req.eval_seed, "seed of the evaluation starts and pairs (default: 1)");
  sub->add_option("--curve-starts", cli->req.curve_starts, "starts per learning-curve point, [0, 1e6] (default: 100)")->check(CLI::Range(0, 1000000));
  sub->add_option("--curve-pairs", cli->req.curve_pairs, "state pairs per learning-curve point, [0, 1e6] (default: 100)")->check(CLI::Range(0, 1000000));
  sub->add_option("--checkpoints", cli->req.checkpoints,
                  "SAC/PPO checkpoints spread over the budget: validated, best kept, one curve point each, [1, 100000] (default: 20)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--reference-horizon", cli->req.reference_horizon,
                  "steps of the reference rollouts (ground-truth returns of the first TTPI seed's policy), [1, 1e6] (default: 1000)")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--threads", cli->req.threads, "OpenMP and libtorch threads of each job, [1, 256] (default: 1)")->check(CLI::Range(1, 256));
  sub->add_option("--clock", cli->req.clock,
                  "clock of training times and time budgets: wall, or cpu (each job's process CPU time: what a shared machine does not "
                  "stretch; with --threads 1 the wall time of an idle core) (default: wall)")
      ->check(CLI::IsMember({"wall", "cpu"}));
  sub->add_option("--csv", cli->csv, "write the summary: one row per budget, skill and method (means, stds, mins, the paper's cells)");
  sub->add_option("--svg", cli->svg, "write bar charts of the first budget's success and value prediction next to the paper's");
  sub->add_option("--svg-dir", cli->svg_dir, "write learning curves, one SVG per budget and skill (table1_<budget>_<skill>.svg)");
  sub->add_flag("--report-only", cli->report_only, "print the tables of what OUT holds now, run nothing (e.g. while a batch runs)");
  sub->add_option("--job-spec", cli->job_spec, "(internal) run the one job described in this file and exit")->group("");
  sub->callback([cli] { run(*cli); });
}

}  // namespace lsp::trainer
