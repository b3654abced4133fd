// A tiny-profile training of every skill writes a store file that loads back into the same policy and
// value, and the trained policy succeeds more often than the untrained (reward-greedy) one.
#include <catch2/catch.hpp>

#include <random>

#include "common/policy/skill_model.hpp"
#include "common/store/model_store.hpp"
#include "tests/temp_dir.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/profiles.hpp"
#include "trainer/ttpi/skill_store.hpp"

using namespace lsp;

TEST_CASE("tiny training of each skill stores a loadable model that beats the untrained policy", "[trainer][slow]") {
  const test::TempDir dir("skills");
  for (const std::string name : {"push", "pivot", "pull", "pick"}) {
    DYNAMIC_SECTION(name) {
      const trainer::TrainingProfile prof = trainer::make_profile("tiny", name);
      const auto skill = skills::make_skill(name, prof.skill_overrides);
      const trainer::TtpiResult res = trainer::train_ttpi(*skill, prof.ttpi);
      REQUIRE(res.iterations == prof.ttpi.iterations);
      // history[0] is the initial policy (argmax of the reward) on the same validation starts.
      const double untrained = res.history.front().validation_success;
      const double trained = res.history[res.model_iteration].validation_success;
      INFO(name << ": validation success " << untrained << " -> " << trained);
      CHECK(trained > untrained);

      const auto file = store::model_path(dir.path(), name);
      store::save_model(file, trainer::make_store_model(*skill, prof, res, std::nullopt, res.seconds));
      const policy::SkillModel m = policy::load_skill_model(dir.path(), name);
      CHECK(m.skill->name() == name);
      CHECK(m.skill->state_grid() == skill->state_grid());
      CHECK(m.metadata["value_units"] == "reward");
      // The stored model is the in-memory one (HDF5 float64 round trip is exact): same actions, same V.
      std::mt19937_64 rng(1);
      const tt::PointBatch x = trainer::sample_states(skill->state_grid(), 64, 1.0, rng);
      tt::PointBatch u_mem, u_file;
      res.policy_function(*skill)(x, u_mem);
      m.policy_function()(x, u_file);
      CHECK(u_mem == u_file);
      CHECK(m.value_at(x) == res.value.eval(skill->state_grid(), x));
    }
  }
}

TEST_CASE("train_skills shares the pick model with place and both load", "[trainer][slow]") {
  const test::TempDir dir("share");
  trainer::TrainRequest req;
  req.profile = "tiny";
  req.iterations = 1;
  const auto out = trainer::train_skills({"pick", "place"}, dir.path(), req);
  REQUIRE(out.size() == 2);
  CHECK(out[0].saved);
  CHECK(out[1].saved);
  CHECK(out[1].shared_from == "pick");
  const policy::SkillModel pick = policy::load_skill_model(dir.path(), "pick");
  const policy::SkillModel place = policy::load_skill_model(dir.path(), "place");
  CHECK(place.skill->name() == "place");
  CHECK(place.metadata["shared_from"] == "pick");
  CHECK(store::list_models(dir.path()) == std::vector<std::string>{"pick", "place"});
  std::mt19937_64 rng(2);
  const tt::PointBatch x = trainer::sample_states(pick.skill->state_grid(), 16, 1.0, rng);
  CHECK(pick.value_at(x) == place.value_at(x));
}

TEST_CASE("resolve_profile names the flag and the range of a bad override", "[trainer]") {
  trainer::TrainRequest r;
  r.eps = 0.0;
  REQUIRE_THROWS_WITH(trainer::resolve_profile("push", r), Catch::StartsWith("--eps: 0 is outside (0, inf)"));
  r = {};
  r.rmax = 0;
  REQUIRE_THROWS_WITH(trainer::resolve_profile("push", r), Catch::StartsWith("--rmax: 0 is outside [1, "));
  r = {};
  r.nodes = 1;
  REQUIRE_THROWS_WITH(trainer::resolve_profile("pull", r), Catch::StartsWith("--nodes: 1 is outside [2, 100000]"));
  r = {};
  r.profile = "fast";
  REQUIRE_THROWS_WITH(trainer::resolve_profile("pull", r), Catch::StartsWith("--profile") && Catch::Contains("quick, paper, tiny"));
  r = {};
  REQUIRE_THROWS_WITH(trainer::resolve_profile("shove", r), Catch::Contains("unknown skill 'shove'"));
}

TEST_CASE("value_prediction counts pairs whose V and Rc differences agree in sign", "[trainer]") {
  Eigen::VectorXd v(6), rc(6);
  v << 1, 2, 5, 3, 0, 0;
  rc << -4, -1, 2, 7, 1, 1;  // pair 0 agrees (both <0), pair 1 disagrees, pair 2 ties on both sides: agrees
  CHECK(trainer::value_prediction(v, rc) == Approx(2.0 / 3.0));
  REQUIRE_THROWS_WITH(trainer::value_prediction(Eigen::VectorXd(3), Eigen::VectorXd(3)), Catch::Contains("even"));
}

TEST_CASE("spread_of gives nearest-rank median, 90th percentile and maximum", "[trainer]") {
  Eigen::VectorXd v(10);
  v << 7, 3, 10, 1, 9, 2, 8, 4, 6, 5;
  const trainer::Spread s = trainer::spread_of(v);
  CHECK(s.median == 5.0);  // rank ceil(0.5 * 10) = 5
  CHECK(s.p90 == 9.0);     // rank ceil(0.9 * 10) = 9
  CHECK(s.max == 10.0);
  const trainer::Spread none = trainer::spread_of(Eigen::VectorXd());
  CHECK(none.max == 0.0);
}

TEST_CASE("final errors of a policy that stands still are the starts' own goal errors", "[trainer]") {
  for (const std::string name : {"pivot", "push", "pull"}) {
    const auto skill = skills::make_skill(name);
    // Zero velocity on every continuous action axis; push keeps its current face (column f_c).
    int face = -1;
    for (int k = 0; k < skill->state_grid().dims(); ++k)
      if (skill->state_grid().axis(k).name() == "f_c") face = k;
    const policy::PolicyFunction still = [&](const tt::PointBatch& x, tt::PointBatch& u) {
      u = tt::PointBatch::Zero(x.rows(), skill->action_grid().dims());
      if (face >= 0) u.col(u.cols() - 1) = x.col(face);
    };
    trainer::EvalConfig c;
    c.starts = 200, c.pairs = 0, c.rollout.steps = 5;
    const trainer::EvalResult r = trainer::evaluate(*skill, still, [](const tt::PointBatch& x) { return Eigen::VectorXd::Zero(x.rows()); }, c);
    std::mt19937_64 rng(c.seed);
    const tt::PointBatch starts = trainer::sample_states(skill->state_grid(), c.starts, c.start_fraction, rng);
    Eigen::VectorXd pos(starts.rows()), ori(starts.rows());
    skill->goal_errors(starts, pos, ori);
    INFO(name);
    CHECK(r.final_position_error.max == Approx(pos.maxCoeff()).margin(1e-12));
    CHECK(r.final_orientation_error.median == Approx(trainer::spread_of(ori).median).margin(1e-12));
  }
}
