#pragma once
// Test fixtures for the planner: a synthetic skill library whose value functions are exact low-rank
// TTs of known smooth functions on the real skills' state grids (stand-ins until trained models exist),
// and the paths of the domain files.

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/skills/registry.hpp"
#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "common/tt/tensor_train.hpp"
#include "planner/core/objective.hpp"

namespace lsp::planner::test {

inline std::string domains_dir() { return LSP_DOMAINS_DIR; }

/// T(i) = sum_k f_k(i_k) as an exact rank-2 TT (the rank-2 "sum" form).
inline tt::TensorTrain sum_tt(const std::vector<Eigen::VectorXd>& f) {
  const int d = static_cast<int>(f.size());
  std::vector<Eigen::MatrixXd> cores(d);
  std::vector<int> sizes(d);
  for (int k = 0; k < d; ++k) {
    const int n = static_cast<int>(f[k].size());
    sizes[k] = n;
    const int rl = k == 0 ? 1 : 2, rr = k == d - 1 ? 1 : 2;
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(rl * n, rr);
    for (int i = 0; i < n; ++i) {
      // Row a + rl i holds G_k[a, i, :].
      if (d == 1) {
        c(i, 0) = f[k](i);
      } else if (k == 0) {
        c(i, 0) = f[k](i), c(i, 1) = 1.0;
      } else if (k == d - 1) {
        c(0 + 2 * i, 0) = 1.0, c(1 + 2 * i, 0) = f[k](i);
      } else {
        c(0 + 2 * i, 0) = 1.0, c(1 + 2 * i, 0) = f[k](i), c(1 + 2 * i, 1) = 1.0;
      }
    }
    cores[k] = c;
  }
  return tt::TensorTrain(cores, sizes);
}

/// Synthetic value of a skill: V(s) = -sum_k (s_k / l_k)^2 with l = 0.5 m for positions and pi for
/// angles (the Eq. 11 normalisers; the record says which columns are which), the contact columns (push
/// face and gap) contributing nothing; a skill regulated to a goal column (pivot):
/// V = -((beta - beta_goal) / pi)^2 (rank 3: beta^2 - 2 beta beta_goal + beta_goal^2).
inline store::Model synthetic_model(const std::string& skill) {
  const skills::SkillRecord& rec = skills::skill_record(skill);
  const auto sk = rec.make(nlohmann::json::object());
  const tt::Grid& g = sk->state_grid();
  store::Model m;
  m.skill = skill;
  m.metadata["value_units"] = "reward";  // store/value_units.hpp: the values are summed as they are
  if (rec.goal_column >= 0) {
    const auto& a = g.axis(0);
    const auto& b = g.axis(1);
    const double s = -1.0 / (lsp::kPi * lsp::kPi);
    Eigen::MatrixXd c0(a.size(), 3), c1(3 * b.size(), 1);
    for (int i = 0; i < a.size(); ++i) c0.row(i) << s * a.node(i) * a.node(i), s * a.node(i), s;
    for (int j = 0; j < b.size(); ++j) c1.block(3 * j, 0, 3, 1) << 1.0, -2.0 * b.node(j), b.node(j) * b.node(j);
    m.tensors["value"] = {g, tt::TensorTrain({c0, c1}, {a.size(), b.size()})};
    return m;
  }
  std::vector<Eigen::VectorXd> f;
  for (int k = 0; k < g.dims(); ++k) {
    const auto& ax = g.axis(k);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(ax.size());
    const auto in = [k](const std::vector<int>& cols) { return std::find(cols.begin(), cols.end(), k) != cols.end(); };
    const bool ignore = ax.is_categorical() || in(rec.contact_columns);
    const bool angle = !ignore && in(rec.angle_columns);
    if (!ignore)
      for (int i = 0; i < ax.size(); ++i) v(i) = -std::pow(ax.node(i) / (angle ? lsp::kPi : 0.5), 2);
    f.push_back(v);
  }
  m.tensors["value"] = {g, sum_tt(f)};
  return m;
}

inline SkillLibrary synthetic_library() {
  SkillLibrary lib;
  for (const std::string& s : skills::skill_names()) lib[s] = synthetic_model(s);
  return lib;
}

}  // namespace lsp::planner::test

#include <random>

#include "common/base/text.hpp"
#include "planner/bench/benchmark_data.hpp"
#include "planner/core/geometry.hpp"
#include "planner/core/planner.hpp"

namespace lsp::planner::test {

/// Operator or action names joined with '-' (the skeleton families' spelling).
inline std::string join(const std::vector<std::string>& v) { return lsp::join(v, "-"); }

/// A random target of domain `d` from its benchmarks.json (the benchmarks' targets); `flipped`
/// selects the variant of a domain whose targets alternate (PPM: flipped or flat).
inline Target random_target(const PlanningDomain& d, std::mt19937_64& rng, bool flipped = true) {
  return bench::random_target(bench::load_benchmarks(domains_dir() + "/" + d.name).targets, d.geometry, rng, flipped);
}

}  // namespace lsp::planner::test
