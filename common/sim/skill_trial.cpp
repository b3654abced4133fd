#include "common/sim/skill_trial.hpp"

#include <stdexcept>

#include "common/sim/executor.hpp"
#include "common/sim/skill_execution.hpp"
#include "common/skills/registry.hpp"

namespace lsp::sim {

std::vector<TrialOutcome> trial_skill(const skills::Skill& skill, const policy::PolicyFunction& policy, const SceneSpec& scene,
                                      const tt::PointBatch& starts, double horizon_s) {
  return trial_skill(skill, [&policy](const SimWorld&, const SegmentGoal&) { return policy; }, scene, starts, horizon_s);
}

std::vector<TrialOutcome> trial_skill(const skills::Skill& skill, const SegmentPolicy& policy_for, const SceneSpec& scene,
                                      const tt::PointBatch& starts, double horizon_s) {
  const skills::SkillRecord& record = skills::skill_record(skill.name());
  const SkillExecution& mapping = skill_execution(skill.name());
  if (starts.cols() != record.state_dims)
    throw std::invalid_argument("trial of " + skill.name() + ": starts have " + std::to_string(starts.cols()) + " columns, the skill state " +
                                std::to_string(record.state_dims));
  // The hand settles on the staged start (pads squeezing, contacts at rest) before the policy starts.
  constexpr double kSettle_s = 0.3;
  constexpr double kSoftness_m = 1e-3;
  std::vector<TrialOutcome> out(static_cast<std::size_t>(starts.rows()));
  for (Eigen::Index p = 0; p < starts.rows(); ++p) {
    TrialOutcome& o = out[static_cast<std::size_t>(p)];
    SimWorld world(scene);
    // The hook (PM) out of the way: along the table's near edge, from its corner.
    if (scene.has_tool) world.set_tool_pose(Eigen::Vector3d(scene.table_x_lo + scene.hook_thickness, scene.table_y_lo + scene.hook_thickness, 0.0));
    const std::optional<SkillExecution::Stage> st = mapping.stage(world, starts.row(p).transpose(), record.execution_holds_object);
    // A start the scene cannot show: the object off the table or through the wall, the hand out of
    // reach, or in the table, the wall or the object (more than the contacts' softness, solimp
    // width 1 mm).
    if (!st || !world.object_over_table() || !world.hand_within_reach() || world.deepest_penetration() > kSoftness_m) continue;
    o.staged = true;
    Executor ex(world, Perturbation{});
    const double t0 = world.time();
    ex.grip(st->fingers, kSettle_s);
    o.start = mapping.state(world, ex.truth(), st->goal);
    // Polled every control period (before its command): tally the last period's clipping and contacts
    // (by geom ids; named once the segment is over).
    std::vector<SimWorld::GeomPair> touching;
    std::map<SimWorld::GeomPair, int> contacts;
    ex.set_stop([&] {
      const SimWorld::Clipped& c = world.last_clipped();
      ++o.periods;
      o.clipped_reach += c.reach, o.clipped_box += c.box, o.clipped_speed += c.speed, o.clipped_rate += c.rate;
      world.touching_geom_pairs(touching);
      for (const SimWorld::GeomPair& k : touching) ++contacts[k];
      return false;
    });
    const int transfers0 = ex.transfers();
    const SegmentResult r = ex.run_segment(skill, policy_for(world, st->goal), mapping, st->goal, horizon_s);
    o.success = r.success;
    o.end = r.end;
    o.sim_s = world.time() - t0;
    o.final = mapping.state(world, ex.truth(), st->goal);
    o.transfers = ex.transfers() - transfers0;
    for (const auto& [k, n] : contacts) o.contacts[world.pair_name(k)] += n;
    o.samples = ex.samples();
  }
  return out;
}

}  // namespace lsp::sim
