#include "planner/core/planner.hpp"

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include <time.h>

#include <omp.h>
#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "common/store/value_units.hpp"
#include "planner/core/optimizer.hpp"
#include "planner/core/search_registry.hpp"

namespace lsp::planner {
namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// CPU time of the calling thread, ms.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A seed per skeleton, so that a skeleton's result does not depend on when the search reaches it.
std::uint64_t skeleton_seed(std::uint64_t seed, const std::vector<int>& ops) {
  std::uint64_t h = splitmix(seed);
  for (int op : ops) h = splitmix(h ^ static_cast<std::uint64_t>(op + 1));
  return h;
}

struct CacheEntry {
  bool reached = false;
  /// Rejected by the structural error bound, never optimised.
  bool screened = false;
  StructuralBound bound;
  /// Order in which the search first reached it.
  int order = 0;
  Solution solution;
  /// A CEM-MD run paused when it first reached the target (PlannerConfig::first_solution_error),
  /// with its objective; finish() resumes it to convergence.
  std::unique_ptr<SkeletonObjective> objective;
  std::unique_ptr<OptimizerRun> run;
  /// Reported to PlannerConfig::on_progress as a new solution.
  bool announced = false;
};

// Optimises skeletons once each; remembers the result.
class SkeletonCache {
 public:
  SkeletonCache(const PlanningDomain& d, const SkillLibrary& lib, const PlanQuery& q, const PlannerConfig& c, ObjectiveConfig oc,
                Clock::time_point t0)
      : domain_(d), library_(lib), query_(q), config_(c), objective_config_(oc), t0_(t0),
        optimizer_(make_optimizer(q.optimizer, c.optimizer_options)),
        threshold_(c.error_threshold > 0 ? c.error_threshold : d.geometry.success_error) {}

  const CacheEntry& get(const std::vector<int>& ops) {
    const auto it = cache_.find(ops);
    if (it != cache_.end()) return it->second;
    CacheEntry e;
    e.order = static_cast<int>(cache_.size());
    Solution& s = e.solution;
    for (int op : ops) {
      s.skeleton.push_back(domain_.task.operators[op].name);
      s.actions.push_back(domain_.task.operators[op].action_name);
    }
    auto obj = std::make_unique<SkeletonObjective>(domain_.geometry, library_, s.actions, query_.initial, query_.target, objective_config_);
    const std::uint64_t seed = skeleton_seed(query_.seed, ops);
    if (config_.screen) e.bound = obj->structural_bound(8, seed);
    if (config_.screen && e.bound.bound >= threshold_) {
      ++screened_;
      e.screened = true;
      return cache_.emplace(ops, std::move(e)).first->second;
    }
    OptimizerResult r;
    ++calls_;
    if (config_.first_solution_error > 0) {
      // Pause as soon as the best sample reaches the target tightly enough (an optimiser that can
      // pause: CEM-MD); finish() resumes.
      const double first = std::min(config_.first_solution_error, threshold_);
      auto run = optimizer_->start(*obj, seed);
      const SkeletonObjective& o = *obj;
      r = run->run([&](const Eigen::VectorXd& z) { return reaches(o.details(z), first); });
      if (!run->finished()) e.run = std::move(run), e.objective = std::move(obj);
    } else {
      r = optimizer_->optimize(*obj, seed);
    }
    add_times(r);
    s.z = r.z;
    s.evaluation = (e.objective ? *e.objective : *obj).details(r.z);
    e.reached = reaches(s.evaluation, threshold_);
    spdlog::debug("skeleton {}: error {:.4f}, violation {:.2e}, J {:.3f}, {} generations{}, {:.1f} ms", join(s.skeleton, "-"),
                  s.evaluation.final_error, s.evaluation.violation, s.evaluation.objective, r.iterations, e.run ? " (paused)" : "",
                  1e3 * r.seconds);
    return cache_.emplace(ops, std::move(e)).first->second;
  }

  /// Tells the progress callback (once per skeleton) that this cached skeleton reached the target.
  void announce(const std::vector<int>& ops) {
    CacheEntry& e = cache_.at(ops);
    if (!config_.on_progress || !e.reached || e.announced) return;
    e.announced = true;
    config_.on_progress(ProgressEvent::solution, e.solution, ms_since(t0_));
  }

  /// The skeleton's solution with its optimisation finished: a paused run is resumed to convergence
  /// (unless the search timed out), and its result replaces the first one when it still reaches the
  /// target (it has the higher objective: the run keeps the best sample seen).
  const Solution& finish(const std::vector<int>& ops, const Termination& term) {
    CacheEntry& e = cache_.at(ops);
    if (e.run && query_.converge && !term.timed_out()) {
      const double before = e.run->result().seconds;
      // Called on each improvement of the run's best: reports it when it reaches the target, and
      // pauses the run for good once the deadline or the stop callback says so (the best so far is kept).
      const CemRun::Enough improved = [&](const Eigen::VectorXd& z) {
        if (config_.on_progress) {
          Solution now = e.solution;
          now.z = z;
          now.evaluation = e.objective->details(z);
          if (reaches(now.evaluation, threshold_)) config_.on_progress(ProgressEvent::improved, now, ms_since(t0_));
        }
        return term.timed_out();
      };
      const OptimizerResult& r = e.run->run(improved);
      add_times(r, before);
      Evaluation ev = e.objective->details(r.z);
      spdlog::debug("skeleton {}: resumed to error {:.4f}, J {:.3f}, {} generations, {:.1f} ms", join(e.solution.skeleton, "-"), ev.final_error,
                    ev.objective, r.iterations, 1e3 * r.seconds);
      if (reaches(ev, threshold_)) e.solution.z = r.z, e.solution.evaluation = std::move(ev);
    }
    e.run.reset();
    e.objective.reset();
    return e.solution;
  }

  /// Every skeleton screened or optimised, in search order.
  std::vector<SkeletonReport> reports() const {
    std::vector<SkeletonReport> out(cache_.size());
    for (const auto& [ops, e] : cache_)
      out[e.order] = {e.solution.skeleton, e.solution.actions, e.screened, e.bound, e.solution.evaluation, e.reached};
    return out;
  }

  int calls() const { return calls_; }
  int screened() const { return screened_; }
  bool reaches(const Evaluation& ev, double error) const { return ev.final_error < error && ev.violation <= config_.violation_tolerance; }
  void add_times(const OptimizerResult& r, double seconds_before = 0.0) {
    optimizer_ms_ += 1e3 * (r.seconds - seconds_before);
    approximation_ms_ += 1e3 * r.approximation_seconds;
    inference_ms_ += 1e3 * r.inference_seconds;
  }
  void add_times(PlanStats& st) const {
    st.optimizer_ms = optimizer_ms_;
    st.approximation_ms = approximation_ms_;
    st.inference_ms = inference_ms_;
  }

 private:
  const PlanningDomain& domain_;
  const SkillLibrary& library_;
  const PlanQuery& query_;
  const PlannerConfig& config_;
  ObjectiveConfig objective_config_;
  Clock::time_point t0_;
  std::unique_ptr<Optimizer> optimizer_;
  double threshold_;
  std::map<std::vector<int>, CacheEntry> cache_;
  int calls_ = 0;
  int screened_ = 0;
  double optimizer_ms_ = 0.0, approximation_ms_ = 0.0, inference_ms_ = 0.0;
};

void add_distinct(std::vector<Solution>& out, const Solution& s) {
  for (const auto& o : out)
    if (o.skeleton == s.skeleton) return;
  out.push_back(s);
}

void sort_solutions(std::vector<Solution>& v) {
  std::stable_sort(v.begin(), v.end(), [](const Solution& a, const Solution& b) { return a.evaluation.objective > b.evaluation.objective; });
}

// One search over skeletons (the query's registry entry), each reaching skeleton optimised once and,
// after the search, resumed to convergence in the order found.
PlanResult run_planner(const PlanningDomain& d, const PlanQuery& q, const PlannerConfig& c, const SearchEntry& entry, SkeletonCache& cache,
                       Clock::time_point t0, double cpu0, const Termination& term) {
  PlanResult res;
  SkeletonEvaluator eval = [&](const std::vector<int>& ops, const pddl::SymbolicState& s) {
    if (term.timed_out()) return false;  // not cached: out of time, nothing learned
    if (q.symbolic_goal && !pddl::satisfies(s, *q.symbolic_goal)) return false;
    const bool reached = cache.get(ops).reached;
    if (reached && res.stats.first_solution_ms < 0) {
      res.stats.first_solution_ms = ms_since(t0);
      res.stats.first_solution_cpu_ms = thread_cpu_ms() - cpu0;
    }
    if (reached) cache.announce(ops);
    return reached;
  };
  const SearchSetup setup{d.task, q.symbolic_init, q.symbolic_goal ? &*q.symbolic_goal : nullptr, eval, c.mcts, q.seed};
  const std::unique_ptr<SkeletonSearch> search = entry.make(setup);
  res.stats.status = to_string(run_search(*search, term));
  res.stats.iterations = search->iterations();
  for (const auto& ops : search->solutions()) add_distinct(res.solutions, cache.finish(ops, term));
  return res;
}

// Sets the calling thread's OpenMP team size for a scope (nthreads-var is per thread).
class OmpThreads {
 public:
  explicit OmpThreads(int n) : old_(omp_get_max_threads()), set_(n > 0) {
    if (set_) omp_set_num_threads(n);
  }
  ~OmpThreads() {
    if (set_) omp_set_num_threads(old_);
  }
  OmpThreads(const OmpThreads&) = delete;
  OmpThreads& operator=(const OmpThreads&) = delete;

 private:
  int old_;
  bool set_;
};

}  // namespace

std::vector<std::string> required_skills(const DomainGeometry& geometry) {
  std::set<std::string> s;
  for (const auto& [name, op] : geometry.operators) s.insert(op.skill);
  return {s.begin(), s.end()};
}

SkillLibrary load_skill_library(const std::filesystem::path& dir, const std::vector<std::string>& skills) {
  SkillLibrary lib;
  for (const auto& s : skills) {
    lib[s] = store::load_skill(dir, s, {"value"});
    store::require_reward_values(lib[s]);
  }
  return lib;
}

PlanningDomain load_planning_domain(const std::filesystem::path& dir) {
  PlanningDomain d;
  d.task = pddl::load_task(dir);
  d.geometry = load_geometry(dir / "geometry.json");
  d.name = d.geometry.domain;
  for (const auto& a : d.task.domain.actions)
    if (!d.geometry.operators.count(a.name))
      throw std::invalid_argument((dir / "geometry.json").string() + ": operators: no spec for PDDL action '" + a.name + "'");
  if (std::filesystem::is_regular_file(dir / "start.json")) d.start = load_start_rules(dir / "start.json", d.task, d.geometry);
  return d;
}

PlanResult plan(const PlanningDomain& domain, const SkillLibrary& library, const PlanQuery& q, const PlannerConfig& config) {
  if (config.threads < 0) throw std::invalid_argument("planner.threads: must be >= 0, got " + std::to_string(config.threads));
  const OmpThreads threads(config.threads);
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_ms();
  Termination term;
  term.max_iterations = q.max_iterations;
  term.solutions = q.solutions;
  term.stop = config.stop;
  if (q.deadline_ms) term.deadline = t0 + std::chrono::microseconds(static_cast<long long>(*q.deadline_ms * 1e3));
  ObjectiveConfig oc;
  oc.lambda = q.lambda;
  const SearchEntry& entry = search_entry(q.search);
  if (entry.needs_symbolic_goal && !q.symbolic_goal) throw std::invalid_argument("symbolic_goal: the " + q.search + " search needs a symbolic goal");
  oc.path_cost = entry.path_cost;
  SkeletonCache cache(domain, library, q, config, oc, t0);
  PlanResult res = run_planner(domain, q, config, entry, cache, t0, cpu0, term);
  sort_solutions(res.solutions);
  res.stats.optimizer_calls = cache.calls();
  res.stats.screened = cache.screened();
  res.tried = cache.reports();
  cache.add_times(res.stats);
  res.stats.elapsed_ms = ms_since(t0);
  return res;
}

}  // namespace lsp::planner
