#include "planner/daemon/planner_state.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <spdlog/spdlog.h>

namespace lsp::planner {

namespace fs = std::filesystem;

namespace {

void require_directory(const fs::path& dir, const char* flag) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw std::invalid_argument(std::string(flag) + " '" + dir.string() + "' is not an existing directory");
}

// Sub-directories holding a domain.pddl, sorted.
std::vector<fs::path> domain_dirs(const fs::path& dir) {
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && fs::is_regular_file(entry.path() / "domain.pddl")) dirs.push_back(entry.path());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

nlohmann::json grid_json(const lsp::tt::Grid& grid) {
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : grid.axes()) {
    nlohmann::json j{{"name", a.name()}, {"kind", a.is_categorical() ? "categorical" : "continuous"}, {"nodes", a.size()}};
    if (a.is_categorical()) {
      j["values"] = a.nodes();
    } else {
      j["lo"] = a.lo();
      j["hi"] = a.hi();
    }
    axes.push_back(std::move(j));
  }
  return axes;
}

nlohmann::json skill_summary(const lsp::store::Model& model, const fs::path& file) {
  nlohmann::json tensors = nlohmann::json::object();
  for (const auto& [name, named] : model.tensors)
    tensors[name] = {{"dims", named.tt.dims()},
                     {"ranks", named.tt.ranks()},
                     {"max_rank", named.tt.max_rank()},
                     {"parameters", named.tt.parameters()},
                     {"axes", grid_json(named.grid)}};
  return {{"name", model.skill}, {"file", file.string()}, {"metadata", model.metadata}, {"tensors", tensors}};
}

nlohmann::json domain_summary(const std::string& name, const pddl::Domain& d, const pddl::Task* task) {
  const auto type_name = [&](int t) { return t >= 0 && t < static_cast<int>(d.types.size()) ? d.types[t].name : "?"; };
  const auto typed = [&](const std::vector<pddl::TypedName>& names) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& n : names) out.push_back(n.name + " - " + type_name(n.type));
    return out;
  };
  nlohmann::json types = nlohmann::json::array();
  for (const auto& t : d.types)
    types.push_back({{"name", t.name}, {"parent", t.parent >= 0 ? nlohmann::json(type_name(t.parent)) : nullptr}});
  nlohmann::json predicates = nlohmann::json::array();
  for (const auto& p : d.predicates) predicates.push_back({{"name", p.name}, {"parameters", typed(p.parameters)}});
  nlohmann::json actions = nlohmann::json::array();
  for (const auto& a : d.actions) actions.push_back({{"name", a.name}, {"parameters", typed(a.parameters)}});
  nlohmann::json j{{"name", name},
                   {"pddl_name", d.name},
                   {"requirements", d.requirements},
                   {"types", types},
                   {"constants", typed(d.constants)},
                   {"predicates", predicates},
                   {"actions", actions},
                   {"has_problem", task != nullptr}};
  if (task != nullptr) {
    nlohmann::json operators = nlohmann::json::array();
    for (const auto& op : task->operators) operators.push_back(op.name);
    j["operators"] = operators;
    j["objects"] = typed(task->problem.objects);
    j["init"] = task->describe(task->init);
    j["has_goal"] = task->goal.has_value();
  }
  return j;
}

}  // namespace

const LoadedSkill* PlannerState::find_skill(const std::string& name) const {
  for (const auto& s : skills)
    if (s.name == name) return &s;
  return nullptr;
}

const LoadedDomain* PlannerState::find_domain(const std::string& name) const {
  for (const auto& d : domains)
    if (d.name == name) return &d;
  return nullptr;
}

std::shared_ptr<const PlannerState> load_planner_state(const PlannerStateOptions& options, std::uint64_t generation) {
  require_directory(options.store_dir, "--store");
  require_directory(options.domains_dir, "--domains");
  auto state = std::make_shared<PlannerState>();
  state->options = options;
  state->generation = generation;
  std::vector<std::string> failures;

  for (const auto& skill : lsp::store::list_models(options.store_dir)) {
    const fs::path file = lsp::store::model_path(options.store_dir, skill);
    try {
      LoadedSkill loaded{skill, file, lsp::store::load_skill(options.store_dir, skill), {}};
      loaded.summary = skill_summary(loaded.model, file);
      state->skills.push_back(std::move(loaded));
    } catch (const std::exception& e) {
      failures.push_back(e.what());  // StoreError messages already name the file
    }
  }

  for (const auto& dir : domain_dirs(options.domains_dir)) {
    const std::string name = dir.filename().string();
    try {
      LoadedDomain loaded{name, dir, pddl::load_domain(dir / "domain.pddl"), nullptr, {}};
      if (fs::is_regular_file(dir / "problem.pddl"))
        loaded.task = std::make_shared<const pddl::Task>(pddl::load_task(dir));
      loaded.summary = domain_summary(name, loaded.domain, loaded.task.get());
      loaded.summary["dir"] = dir.string();
      // The geometric spec as written (angles may be "pi/2" strings), so that a client can draw plans
      // without the domain's files; the plan service validates it for planning.
      if (fs::is_regular_file(dir / "geometry.json")) {
        std::ifstream in(dir / "geometry.json");
        const nlohmann::json geometry = nlohmann::json::parse(in, nullptr, false);
        if (!geometry.is_discarded()) loaded.summary["geometry"] = geometry;
      }
      state->domains.push_back(std::move(loaded));
    } catch (const std::exception& e) {
      failures.push_back(std::string("domain '") + name + "': " + e.what());  // ParseError names file and line
    }
  }

  if (!failures.empty()) {
    if (!options.allow_partial) {
      std::string message = std::to_string(failures.size()) + " file(s) failed to load (use --allow-partial to skip them):";
      for (const auto& f : failures) message += "\n  " + f;
      throw std::runtime_error(message);
    }
    for (const auto& f : failures) spdlog::warn("skipped: {}", f);
    state->skipped = std::move(failures);
  }
  {
    // Planning needs the geometry of a domain as well; what cannot be planned in is logged, not fatal.
    std::vector<lsp::store::Model> models;
    for (const auto& s : state->skills) models.push_back(s.model);
    std::vector<fs::path> dirs;
    for (const auto& d : state->domains) dirs.push_back(d.dir);
    state->plan_service = make_plan_service(models, dirs, options.value_round, options.optimizer_options);
    for (const auto& k : state->plan_service->skipped) spdlog::info("plan service: {}", k);
    for (auto& s : state->skills) {
      const auto it = state->plan_service->value_rounding.find(s.name);
      if (it == state->plan_service->value_rounding.end()) continue;
      s.summary["planning_value"] = to_json(it->second);
      spdlog::info("{}: value rounded for planning at {:g}: max rank {} -> {}, max change {:.3g} of V's range over {} random states", s.name,
                   it->second.rel_tol, *std::max_element(it->second.ranks_before.begin(), it->second.ranks_before.end()),
                   *std::max_element(it->second.ranks_after.begin(), it->second.ranks_after.end()), it->second.max_error_fraction,
                   it->second.probes);
    }
    // A domain whose skills are not all in the store cannot be planned in: said at every load, listed
    // under `skipped` and in `unplannable` (its plans fail with not_ready; see check_reload).
    for (const auto& [name, domain] : state->plan_service->domains) {
      const std::vector<std::string> missing = missing_skills(*state->plan_service, name);
      if (missing.empty()) continue;
      std::string files;
      for (const auto& m : missing) files += (files.empty() ? "" : ", ") + lsp::store::model_path(options.store_dir, m).string();
      const std::string why = "domain '" + name + "': cannot be planned in: no model for its skill(s) (missing " + files + ")";
      spdlog::warn("{}", why);
      state->skipped.push_back(why);
      state->unplannable.push_back(name);
    }
  }
  state->loaded_at = std::chrono::system_clock::now();
  spdlog::info("loaded {} skill(s) from '{}' and {} domain(s) from '{}' (generation {})", state->skills.size(),
               options.store_dir.string(), state->domains.size(), options.domains_dir.string(), generation);
  return state;
}

void check_reload(const PlannerState& current, const PlannerState& next) {
  if (next.options.allow_partial) return;
  std::string lost;
  for (const auto& name : next.unplannable)
    if (std::find(current.unplannable.begin(), current.unplannable.end(), name) == current.unplannable.end())
      for (const auto& why : next.skipped)
        if (why.rfind("domain '" + name + "': cannot be planned in", 0) == 0) lost += "\n  " + why;
  if (!lost.empty())
    throw std::runtime_error("the new store would leave domain(s) that can be planned in now without a skill model "
                             "(use --allow-partial to serve them anyway):" + lost);
}

nlohmann::json load_summary(const PlannerState& state) {
  nlohmann::json skills = nlohmann::json::array();
  for (const auto& s : state.skills) skills.push_back(s.name);
  nlohmann::json domains = nlohmann::json::array();
  for (const auto& d : state.domains) domains.push_back(d.name);
  return {{"generation", state.generation}, {"skills", skills}, {"domains", domains}, {"skipped", state.skipped}};
}

}  // namespace lsp::planner
