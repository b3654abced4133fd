#include "planner/bench/bench_planning.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <set>
#include <stdexcept>
#include <system_error>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"

namespace lsp::planner::bench {

const std::vector<std::string>& domain_names() {
  static const std::vector<std::string> names = {"npm", "ppm", "pm"};
  return names;
}

std::filesystem::path default_store_dir() { return std::filesystem::path(LSP_SOURCE_DIR) / "models" / "store"; }
std::filesystem::path default_domains_dir() { return std::filesystem::path(LSP_SOURCE_DIR) / "models" / "domains"; }

std::vector<std::string> ensure_store(const std::filesystem::path& dir, const std::vector<std::string>& skills, const std::string& profile,
                                      std::uint64_t seed) {
  std::vector<std::string> missing;
  for (const std::string& s : skills)
    if (!std::filesystem::exists(store::model_path(dir, s))) missing.push_back(s);
  if (missing.empty()) return missing;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("--store '" + dir.string() + "': cannot create the directory: " + ec.message());
  std::string list;
  for (const auto& s : missing) list += (list.empty() ? "" : ", ") + s;
  spdlog::info("store '{}' lacks {}: training them with lsp-train, TTPI profile '{}' (seed {})", dir.string(), list, profile, seed);
  // The planner never links the trainer: the store is the contract, lsp-train the one that writes it.
  std::vector<std::string> args = {LSP_TRAIN_BINARY, "train"};
  args.insert(args.end(), missing.begin(), missing.end());
  for (const std::string& a : {std::string("--store"), dir.string(), std::string("--profile"), profile, std::string("--seed"), std::to_string(seed)})
    args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
    throw std::runtime_error("cannot start '" + args[0] + "' to train the missing skills");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("--store '" + dir.string() + "': '" + args[0] + " train' failed (status " + std::to_string(status) + ")");
  for (const std::string& s : missing)
    if (!std::filesystem::exists(store::model_path(dir, s)))
      throw std::runtime_error("--store '" + dir.string() + "': training " + s + " saved no model");
  return missing;
}

std::vector<std::string> skills_for(const std::vector<planner::PlanningDomain>& domains) {
  std::set<std::string> all;
  for (const auto& d : domains)
    for (const auto& s : planner::required_skills(d.geometry)) all.insert(s);
  return {all.begin(), all.end()};
}

planner::Target random_target(const planner::DomainGeometry& g, std::mt19937_64& rng, bool flipped) {
  using namespace planner;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Always five draws, whatever the domain, so target k of a sequence depends only on the seed and k.
  double r[5];
  for (double& v : r) v = u(rng);
  auto in = [](double z, double lo, double hi) { return lo + (hi - lo) * z; };
  const double pi = lsp::kPi;
  Target t;
  t.value = g.initial;
  t.scored = {kOx, kOy, kOz, kOroll, kOpitch, kOyaw};
  Eigen::VectorXd& v = t.value;
  // Which face ends up down after the flip: roll or pitch by +-pi/2.
  const int rep = std::min(3, static_cast<int>(4 * r[4]));
  auto flip = [&]() {
    v(kOroll) = rep == 0 ? pi / 2 : rep == 2 ? -pi / 2 : 0.0;
    v(kOpitch) = rep == 1 ? -pi / 2 : rep == 3 ? pi / 2 : 0.0;
  };
  if (g.domain == "npm") {
    // The box rests on a side face after the flip: a roll stands its body y extent up, a pitch its x extent.
    const double up = rep % 2 == 0 ? g.scene.object_size.y() : g.scene.object_size.x();
    v(kOx) = in(r[0], 0.35, 0.65), v(kOy) = in(r[1], -0.1, 0.15), v(kOz) = 0.5 * up, v(kOyaw) = in(r[3], -pi, pi);
    flip();
  } else if (g.domain == "ppm") {
    v(kOx) = in(r[0], 0.4, 0.6), v(kOy) = in(r[1], -0.15, 0.15), v(kOz) = in(r[2], 0.15, 0.3), v(kOyaw) = in(r[3], -pi, pi);
    v(kOroll) = v(kOpitch) = 0.0;
    if (flipped) flip();
  } else {
    v(kOx) = in(r[0], 0.35, 0.55), v(kOy) = in(r[1], -0.2, 0.2), v(kOz) = in(r[2], 0.1, 0.3), v(kOyaw) = in(r[3], -pi, pi);
    v(kOroll) = v(kOpitch) = 0.0;
  }
  return t;
}

std::string join_actions(const std::vector<std::string>& actions) { return join(actions, "-"); }

}  // namespace lsp::planner::bench
