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

std::string join_actions(const std::vector<std::string>& actions) { return join(actions, "-"); }

}  // namespace lsp::planner::bench
