// SAC and PPO on a trivial 1-D skill: they must learn to drive the state to the origin (returns well
// above doing nothing) and produce finite critics that rank states the right way round.
#include <algorithm>
#include <cmath>
#include <random>

#include <omp.h>

#include <catch2/catch.hpp>

#include "common/policy/rollout.hpp"
#include "common/skills/push.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/tensor_train.hpp"
#include "tests/temp_dir.hpp"
#include "trainer/rl/continuous_actions.hpp"
#include "trainer/rl/ppo.hpp"
#include "trainer/rl/rl_agent.hpp"
#include "trainer/rl/sac.hpp"

namespace {

using lsp::tt::PointBatch;

/// x <- clip(x + u dt, -1, 1) on [-1, 1], u in [-1, 1], dt = 0.1 s; r = -|x| - 0.01 |u|; success |x| < 0.03.
class Integrator1d final : public lsp::skills::Skill {
 public:
  Integrator1d() : Skill("integrator1d", 0.1, "test", 1.0) {
    params_.add_state_axis(lsp::skills::AxisSpec::continuous("x", "m", "test", -1.0, 1.0, 21));
    params_.add_action_axis(lsp::skills::AxisSpec::continuous("u", "m/s", "test", -1.0, 1.0, 21));
    finish();
  }
  void step(const PointBatch& x, const PointBatch& u, PointBatch& x_next) const override {
    check_batch(x, u);
    PointBatch out = (x + dt() * u.cwiseMax(-1.0).cwiseMin(1.0)).cwiseMax(-1.0).cwiseMin(1.0);
    x_next = std::move(out);
  }
  void reward(const PointBatch& x, const PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const override {
    check_batch(x, u);
    r = -(x.col(0).cwiseAbs() + 0.01 * u.col(0).cwiseAbs());
  }
  void goal_errors(const PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const override {
    check_error_sizes(x, position_m, orientation_rad);
    position_m = x.col(0).cwiseAbs();
    orientation_rad.setZero();
  }
};

constexpr int kHorizon = 50;

/// 64 evaluation starts, uniform on [-1, 1], fixed seed.
PointBatch eval_starts() {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointBatch x(64, 1);
  for (int p = 0; p < x.rows(); ++p) x(p, 0) = u(rng);
  return x;
}

double mean_return(const lsp::skills::Skill& skill, const lsp::policy::PolicyFunction& pi) {
  lsp::policy::RolloutConfig rc;
  rc.steps = kHorizon;
  return lsp::policy::rollout(skill, pi, eval_starts(), rc).discounted_return.mean();
}

/// Returns of doing nothing (u = 0) and of the optimal policy (full speed to the origin, then hold):
/// the whole gap control can close.
std::pair<double, double> reference_returns(const lsp::skills::Skill& skill) {
  const lsp::policy::PolicyFunction zero = [](const PointBatch& x, PointBatch& u) { u = PointBatch::Zero(x.rows(), 1); };
  const lsp::policy::PolicyFunction best = [](const PointBatch& x, PointBatch& u) {
    u = (-x / 0.1).cwiseMax(-1.0).cwiseMin(1.0);
  };
  return {mean_return(skill, zero), mean_return(skill, best)};
}

/// The critic must be finite on the whole box and rank the origin above the far ends: from x = 0 the
/// optimal return is 0, from |x| = 0.9 it is at most -(0.9 + 0.8 + ... + 0.1) 0.99^8 < -4.1 (nine steps
/// at full speed), and a policy that closes half the gap to the optimum keeps that order by a wide margin.
void check_critic(const lsp::trainer::RlAgent& agent) {
  PointBatch x(101, 1);
  for (int i = 0; i < 101; ++i) x(i, 0) = -1.0 + 0.02 * i;
  const Eigen::VectorXd v = agent.value(x);
  REQUIRE(v.size() == 101);
  REQUIRE(v.allFinite());
  INFO("V(-0.9) " << v(5) << ", V(0) " << v(50) << ", V(0.9) " << v(95));
  CHECK(v(50) > v(5));
  CHECK(v(50) > v(95));
}

// Margin: the trained deterministic policy must close at least half the gap between doing nothing
// (R0 ~ -0.5 * sum_{t<50} 0.99^t ~ -19.8) and the optimum (R* ~ -3). A policy that has not learned the
// sign of the control stays near R0 or below it (pushing away from 0 costs more than doing nothing), so
// the half-way mark separates "learned" from "not learned" with a margin of ~8 reward units, far above
// the spread from network initialisation.
bool closes_half_the_gap(double r, double r0, double r_best) { return r >= r0 + 0.5 * (r_best - r0); }

/// Two agents act and value the evaluation starts bit for bit alike.
void check_same_networks(const lsp::trainer::RlAgent& a, const lsp::trainer::RlAgent& b) {
  const PointBatch x = eval_starts();
  PointBatch ua, ub;
  a.act(x, ua);
  b.act(x, ub);
  CHECK(ua == ub);
  CHECK(a.value(x) == b.value(x));
}

}  // namespace

TEST_CASE("ContinuousActions exposes the continuous push actions and keeps the face", "[rl]") {
  const lsp::skills::PushSkill push;
  const lsp::trainer::ContinuousActions ca(push);
  REQUIRE(ca.dims() == 2);
  REQUIRE(ca.full_dims() == 3);
  CHECK(ca.column(0) == lsp::skills::PushSkill::kVn);
  CHECK(ca.column(1) == lsp::skills::PushSkill::kVt);
  CHECK(ca.lo()(0) == push.action_grid().axis(0).lo());
  CHECK(ca.hi()(1) == push.action_grid().axis(1).hi());
  PointBatch x = PointBatch::Zero(4, 6), u(4, 2), full;
  for (int p = 0; p < 4; ++p) {
    x(p, lsp::skills::PushSkill::kFace) = p;
    u(p, 0) = 0.01 * p;
    u(p, 1) = -0.02 * p;
  }
  ca.expand(x, u, full);
  REQUIRE(full.rows() == 4);
  REQUIRE(full.cols() == 3);
  for (int p = 0; p < 4; ++p) {
    CHECK(full(p, lsp::skills::PushSkill::kVn) == u(p, 0));
    CHECK(full(p, lsp::skills::PushSkill::kVt) == u(p, 1));
    CHECK(full(p, lsp::skills::PushSkill::kNextFace) == p);  // f_n = f_c: no face switch
  }
  REQUIRE_THROWS_WITH(ca.expand(x, PointBatch::Zero(4, 3), full), Catch::Contains("expected N x 6 and N x 2"));
}

TEST_CASE("RL configs are validated with the field, value and range", "[rl]") {
  const Integrator1d skill;
  lsp::trainer::SacConfig sac;
  sac.tau = 0.0;
  REQUIRE_THROWS_WITH(lsp::trainer::train_sac(skill, sac), Catch::Contains("SacConfig.tau") && Catch::Contains("(0, 1]"));
  lsp::trainer::PpoConfig ppo;
  ppo.envs = 0;
  REQUIRE_THROWS_WITH(lsp::trainer::train_ppo(skill, ppo), Catch::Contains("envs = 0") && Catch::Contains("[1, 65536]"));
  REQUIRE_THROWS_WITH(lsp::trainer::sac_profile("fast"), Catch::Contains("'fast'") && Catch::Contains("quick, paper"));
  REQUIRE_THROWS_WITH(lsp::trainer::ppo_profile("quick", "juggle"), Catch::Contains("'juggle'") && Catch::Contains("pivot"));
  for (const auto& name : lsp::skills::skill_names())
    for (const char* profile : {"quick", "paper"}) {
      CHECK_NOTHROW(lsp::trainer::validate(lsp::trainer::sac_profile(profile, name)));
      CHECK_NOTHROW(lsp::trainer::validate(lsp::trainer::ppo_profile(profile, name)));
    }
  REQUIRE_THROWS_WITH(lsp::trainer::RlAgent().value(PointBatch::Zero(1, 1)), Catch::Contains("before training"));
}

// Seeds 1-5 all pass with this config (returns -2.2 to -2.7 against a half-way mark of ~-10.2).
TEST_CASE("SAC learns the 1-D integrator in a few thousand steps", "[rl]") {
  const Integrator1d skill;
  const auto [r0, r_best] = reference_returns(skill);
  lsp::trainer::SacConfig c;
  c.envs = 8;
  c.horizon = kHorizon;
  c.batch_size = 128;
  c.learning_starts = 400;
  c.replay_ratio = 0.5;
  c.seed = 3;

  // The same seed with no gradient step: the untrained network.
  lsp::trainer::SacConfig c0 = c;
  c0.env_steps = c.envs;
  const lsp::trainer::RlAgent untrained = lsp::trainer::train_sac(skill, c0);
  REQUIRE(untrained.stats().gradient_steps == 0);
  const double r_untrained = mean_return(skill, untrained.policy_function());

  c.env_steps = 4000;
  const lsp::trainer::RlAgent agent = lsp::trainer::train_sac(skill, c);
  CHECK(agent.stats().env_steps == 4000);
  CHECK(agent.stats().gradient_steps > 1000);
  CHECK(std::isfinite(agent.stats().final_exploration));
  const double r = mean_return(skill, agent.policy_function());
  INFO("R0 " << r0 << ", R* " << r_best << ", untrained " << r_untrained << ", trained " << r);
  CHECK(r > r_untrained);
  CHECK(closes_half_the_gap(r, r0, r_best));
  check_critic(agent);

  // evaluate_agent draws the same starts as trainer::evaluate does for TTPI: same success and return.
  lsp::trainer::EvalConfig ec;
  ec.starts = 64;
  ec.pairs = 64;
  ec.rollout.steps = kHorizon;
  const lsp::trainer::EvalResult mine = lsp::trainer::evaluate_agent(skill, agent, ec);
  const lsp::tt::TensorTrain flat = lsp::tt::TensorTrain::constant(skill.state_grid().sizes(), 0.0);
  const lsp::trainer::EvalResult ttpi_way = lsp::trainer::evaluate(skill, agent.policy_function(), flat, ec);
  CHECK(mine.success_rate == ttpi_way.success_rate);
  CHECK(mine.mean_return == ttpi_way.mean_return);
  CHECK(mine.value_prediction >= 0.0);
  CHECK(mine.value_prediction <= 1.0);
}

TEST_CASE("PPO learns the 1-D integrator in 60k steps", "[rl]") {
  const Integrator1d skill;
  const auto [r0, r_best] = reference_returns(skill);
  // On-policy PPO needs ~15x SAC's transitions here: its critic only sees the current batch, in which
  // states far from the origin are rare (each episode passes them once). At 8k steps its value was
  // still nearly linear in x (returns already near-optimal), at 40k one seed in five (1-5) still
  // misordered the states; at 60k all five order V(0) above V(+-0.9) by > 3 reward units.
  lsp::trainer::PpoConfig c;
  c.envs = 8;
  c.horizon = kHorizon;
  c.rollout_steps = 50;
  c.minibatch = 100;
  c.env_steps = 60000;
  c.seed = 3;
  const lsp::trainer::RlAgent agent = lsp::trainer::train_ppo(skill, c);
  CHECK(agent.stats().env_steps == 60000);
  REQUIRE(agent.stats().episode_returns.size() == 150);
  const double r = mean_return(skill, agent.policy_function());
  INFO("R0 " << r0 << ", R* " << r_best << ", trained " << r << ", first / last training episodes "
             << agent.stats().episode_returns.front() << " / " << agent.stats().episode_returns.back());
  CHECK(closes_half_the_gap(r, r0, r_best));
  check_critic(agent);
}

TEST_CASE("SAC runs are reproducible for a seed", "[rl]") {
  const Integrator1d skill;
  lsp::trainer::SacConfig c;
  c.envs = 4;
  c.horizon = 20;
  c.batch_size = 32;
  c.learning_starts = 100;
  c.env_steps = 300;
  c.replay_ratio = 0.5;
  c.seed = 11;
  c.threads = 1;
  const int omp_threads = omp_get_max_threads();
  const lsp::trainer::RlAgent a = lsp::trainer::train_sac(skill, c);
  CHECK(omp_get_max_threads() == omp_threads);  // the libtorch thread setting does not leak out
  const lsp::trainer::RlAgent b = lsp::trainer::train_sac(skill, c);
  check_same_networks(a, b);
}

TEST_CASE("Checkpoints: every one is seen, the best by validation success is returned", "[rl]") {
  const Integrator1d skill;
  const PointBatch probe = eval_starts();
  for (const auto kind : {lsp::trainer::RlAgent::Kind::sac, lsp::trainer::RlAgent::Kind::ppo}) {
    INFO((kind == lsp::trainer::RlAgent::Kind::sac ? "sac" : "ppo"));
    // Actions on the probe states at each checkpoint, as the callback saw the networks then.
    std::vector<PointBatch> seen;
    const lsp::trainer::RlCheckpointCallback record = [&](const lsp::trainer::RlCheckpoint&, const lsp::policy::PolicyFunction& pi,
                                                          const lsp::trainer::ValueFunction& v) {
      PointBatch u;
      pi(probe, u);
      seen.push_back(u);
      REQUIRE(v(probe).allFinite());
    };
    lsp::trainer::RlAgent agent;
    if (kind == lsp::trainer::RlAgent::Kind::sac) {
      lsp::trainer::SacConfig c;
      c.envs = 4, c.horizon = 20, c.batch_size = 32, c.learning_starts = 100, c.env_steps = 800, c.replay_ratio = 0.5, c.seed = 5;
      c.checkpoints = 4, c.validation_starts = 16, c.validation_horizon = kHorizon;
      agent = lsp::trainer::train_sac(skill, c, record);
    } else {
      lsp::trainer::PpoConfig c;
      c.envs = 4, c.horizon = 20, c.rollout_steps = 25, c.env_steps = 800, c.seed = 5;
      c.checkpoints = 4, c.validation_starts = 16, c.validation_horizon = kHorizon;
      agent = lsp::trainer::train_ppo(skill, c, record);
    }
    const auto& st = agent.stats();
    REQUIRE(st.checkpoints.size() == 4u);
    REQUIRE(seen.size() == 4u);
    CHECK(st.checkpoints.back().env_steps == 800);
    REQUIRE(st.best_checkpoint >= 0);
    for (std::size_t k = 0; k < st.checkpoints.size(); ++k) {
      // The best is the last checkpoint with the highest validation success.
      if (static_cast<int>(k) < st.best_checkpoint) CHECK(st.checkpoints[k].validation_success <= st.checkpoints[st.best_checkpoint].validation_success);
      if (static_cast<int>(k) > st.best_checkpoint) CHECK(st.checkpoints[k].validation_success < st.checkpoints[st.best_checkpoint].validation_success);
      if (k > 0) CHECK(st.checkpoints[k].env_steps > st.checkpoints[k - 1].env_steps);
    }
    PointBatch u;
    agent.act(probe, u);
    CHECK(u == seen[st.best_checkpoint]);  // the networks of the best checkpoint, bit for bit
    CHECK(st.clock_seconds <= st.train_seconds);
  }
}

TEST_CASE("A time budget stops training: a spent budget runs at most one step", "[rl]") {
  const Integrator1d skill;
  lsp::trainer::SacConfig c;
  c.envs = 4, c.horizon = 20, c.batch_size = 32, c.learning_starts = 100, c.env_steps = 100000000, c.seed = 5;
  // Any clock reading after the first step exceeds this budget, whatever the machine's speed.
  c.time_budget = 1e-12;
  for (const bool cpu : {false, true}) {
    c.cpu_clock = cpu;
    const lsp::trainer::RlAgent a = lsp::trainer::train_sac(skill, c);
    CHECK(a.stats().time_limited);
    CHECK(a.stats().env_steps <= 4);  // at most the step that found the budget spent
    lsp::trainer::PpoConfig p;
    p.envs = 4, p.horizon = 20, p.env_steps = 100000000, p.seed = 5, p.time_budget = 1e-12, p.cpu_clock = cpu;
    const lsp::trainer::RlAgent b = lsp::trainer::train_ppo(skill, p);
    CHECK(b.stats().time_limited);
    CHECK(b.stats().gradient_steps == 0);  // the cut batch is dropped, not learned from
  }
  c.time_budget = -1.0;
  CHECK_THROWS_WITH(lsp::trainer::train_sac(skill, c), Catch::Contains("time_budget"));
}

TEST_CASE("save_agent / load_agent round-trip the networks", "[rl]") {
  const Integrator1d skill;
  lsp::trainer::PpoConfig c;
  c.envs = 4, c.horizon = 20, c.rollout_steps = 25, c.env_steps = 200, c.seed = 9;
  const lsp::trainer::RlAgent a = lsp::trainer::train_ppo(skill, c);
  lsp::test::TempDir dir;
  lsp::trainer::save_agent(a, dir / "ppo.pt");
  const lsp::trainer::RlAgent b = lsp::trainer::load_agent(skill, lsp::trainer::RlAgent::Kind::ppo, c.hidden, c.reward_scale, dir / "ppo.pt");
  check_same_networks(a, b);
  CHECK_THROWS_WITH(lsp::trainer::load_agent(skill, lsp::trainer::RlAgent::Kind::sac, c.hidden, c.reward_scale, dir / "ppo.pt"),
                    Catch::Contains("not a SAC agent"));
}
