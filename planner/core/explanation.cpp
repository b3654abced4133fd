#include "planner/core/explanation.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>

#include "common/base/text.hpp"
#include "planner/core/request.hpp"

namespace lsp::planner {
namespace {

// kind: skill_box (a skill state against its trained box), switch_constraint (value = the violation),
// fixed_coordinate (a final coordinate no subgoal moves, lo = hi = the target), reach (target distance).
struct Bound {
  std::string kind, what;
  double value, lo, hi, by;
};

nlohmann::json to_json(const Bound& b) {
  return {{"kind", b.kind}, {"what", b.what}, {"value", b.value}, {"lo", b.lo}, {"hi", b.hi}, {"by", b.by}};
}

// A skill-state coordinate this close to its box's edge (fraction of the box's extent) is on the edge.
constexpr double kEdgeFraction = 0.01;

std::string step_name(const SkeletonReport& r, std::size_t k) { return fmt::format("step {} ({})", k + 1, r.skeleton[k]); }

// Skill states outside their trained boxes (by more than `slack`, the violation the planner tolerates)
// or on an edge: within kEdgeFraction of the box's extent, because the optimiser stops a binding
// coordinate short of the edge by its last generations' spread, and a hinge penalty leaves it outside
// by up to `slack`. An edge the skeleton itself
// sets (no decision variable moves that column, e.g. a pivot from 0 to 90 degrees) stops nothing.
std::vector<Bound> box_bounds(const SkeletonReport& r, const SkillLibrary& library, double slack) {
  const auto& fixed = r.bound.fixed_states;
  const auto set_by_skeleton = [&](std::size_t k, std::size_t s, int a) {
    return k < fixed.size() && s < fixed[k].size() && a < static_cast<int>(fixed[k][s].size()) && fixed[k][s][a];
  };
  std::vector<Bound> out;
  const Evaluation& ev = r.evaluation;
  for (std::size_t k = 0; k < ev.segment_states.size() && k < ev.skills.size(); ++k) {
    const tt::Grid& grid = library.at(ev.skills[k]).tensor("value").grid;
    for (std::size_t s = 0; s < ev.segment_states[k].size(); ++s) {
      const Eigen::VectorXd& state = ev.segment_states[k][s];
      for (int a = 0; a < grid.dims() && a < state.size(); ++a) {
        const auto& axis = grid.axis(a);
        if (axis.is_categorical()) continue;
        const double v = state(a), lo = axis.lo(), hi = axis.hi();
        const double by = std::max({lo - v, v - hi, 0.0});
        const double edge = std::max(slack, kEdgeFraction * (hi - lo));
        if (std::min(v - lo, hi - v) <= edge && (by > slack || !set_by_skeleton(k, s, a))) {
          const std::string segment = ev.segment_states[k].size() > 1 ? (s == 0 ? " approach" : " carry") : "";
          out.push_back({"skill_box", fmt::format("{}: {}{} state {}", step_name(r, k), ev.skills[k], segment, axis.name()), v, lo, hi, by});
        }
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Bound& a, const Bound& b) { return a.by > b.by; });
  return out;
}

std::vector<Bound> constraint_bounds(const SkeletonReport& r, const PlanningDomain& d, double tolerance) {
  std::vector<Bound> out;
  const auto& sv = r.evaluation.step_violations;
  for (std::size_t k = 0; k < sv.size() && k < r.actions.size(); ++k)
    if (sv[k] > tolerance)
      out.push_back({"switch_constraint", fmt::format("{}: switch constraints {}", step_name(r, k), join(d.geometry.op(r.actions[k]).constraints, ", ")),
                     sv[k], 0.0, 0.0, sv[k]});
  return out;
}

// `slack`: a bound exceeded by no more than this is on its edge.
std::string describe(const Bound& b, double slack) {
  if (b.kind == "switch_constraint") return fmt::format("{} (violated by {:.3f})", b.what, b.value);
  if (b.by > slack) return fmt::format("{} = {:.3f} is outside [{:.3f}, {:.3f}] by {:.3f}", b.what, b.value, b.lo, b.hi, b.by);
  return fmt::format("{} = {:.3f} is at the edge of [{:.3f}, {:.3f}]", b.what, b.value, b.lo, b.hi);
}

struct Family {
  const SkeletonReport* report;
  std::string outcome, reason;
  std::vector<Bound> bounds;
};

Family family(const SkeletonReport& r, const PlanningDomain& d, const SkillLibrary& lib, double threshold, double tolerance) {
  Family f{&r, "", "", {}};
  if (r.screened) {
    f.outcome = "screened";
    std::vector<std::string> parts;
    for (const auto& x : r.bound.fixed) {
      const double diff = std::abs(is_angle(x.coord) ? angle_diff(x.value, x.target) : x.value - x.target);
      if (diff <= 1e-12) continue;
      f.bounds.push_back({"fixed_coordinate", "final " + coord_name(x.coord), x.value, x.target, x.target, diff});
      parts.push_back(fmt::format("{} stays {:.3f} (target {:.3f})", coord_name(x.coord), x.value, x.target));
    }
    f.reason = fmt::format("screened out: whatever its subgoals, {}, so the final error cannot go below {:.3f} (threshold {:.3f})",
                           parts.empty() ? std::string("the scored coordinates stay put") : join(parts, " and "), r.bound.bound, threshold);
    return f;
  }
  const Evaluation& ev = r.evaluation;
  if (r.reached) {
    f.outcome = "reached";
    f.reason = fmt::format("reaches the target: final error {:.4f}, violation {:.1e}", ev.final_error, ev.violation);
    return f;
  }
  f.outcome = "missed";
  const std::vector<Bound> boxes = box_bounds(r, lib, tolerance);
  const std::vector<Bound> constraints = constraint_bounds(r, d, tolerance);
  f.bounds = boxes;
  f.bounds.insert(f.bounds.end(), constraints.begin(), constraints.end());
  std::string cause;
  if (!boxes.empty() && boxes.front().by > tolerance)
    cause = "its best subgoals need a skill state outside the trained box: " + describe(boxes.front(), tolerance);
  else if (!constraints.empty()) cause = "its best subgoals violate " + describe(constraints.front(), 0.0);
  else if (!boxes.empty()) cause = "a skill's trained box stops it: " + describe(boxes.front(), tolerance);
  else cause = "no subgoals the optimiser found get closer";
  f.reason = fmt::format("misses the target: final error {:.4f} (threshold {:.3f}), violation {:.1e}; {}", ev.final_error, threshold, ev.violation,
                         cause);
  return f;
}

// Target positions beyond the robot's planar reach (domains with a reach).
std::vector<Bound> reach_bounds(const DomainGeometry& g, const Target& t) {
  std::vector<Bound> out;
  const Scene& s = g.scene;
  if (!(s.reach < 1e9)) return out;
  const auto scored = [&](int c) { return std::find(t.scored.begin(), t.scored.end(), c) != t.scored.end(); };
  for (const auto& [part, cx] : {std::pair<const char*, int>{"object", kOx}, {"end_effector", kEx}}) {
    if (!scored(cx) || !scored(cx + 1)) continue;
    const double dist = std::hypot(t.value(cx) - s.base_x, t.value(cx + 1) - s.base_y);
    if (dist > s.reach)
      out.push_back({"reach", fmt::format("target.{} x, y: distance from the robot base", part), dist, 0.0, s.reach, dist - s.reach});
  }
  return out;
}

// The target coordinates the nearest configuration reached misses: the largest differences, as few
// as must all be closed for the final error to drop below the threshold.
std::vector<Bound> nearest_bounds(const Eigen::VectorXd& reached, const Target& t, double threshold) {
  std::vector<Bound> all;
  double e2 = 0.0;
  for (int c : t.scored) {
    const double diff = is_angle(c) ? angle_diff(t.value(c), reached(c)) : t.value(c) - reached(c);
    e2 += diff * diff;
    all.push_back({"nearest", "target." + coord_name(c), t.value(c), reached(c), reached(c), std::abs(diff)});
  }
  std::stable_sort(all.begin(), all.end(), [](const Bound& a, const Bound& b) { return a.by > b.by; });
  std::vector<Bound> out;
  for (const auto& b : all) {
    if (e2 < threshold * threshold) break;
    out.push_back(b);
    e2 -= b.by * b.by;
  }
  return out;
}

}  // namespace

nlohmann::json explain_plan(const PlanningDomain& d, const SkillLibrary& lib, const PlanQuery& q, const PlanResult& r, double threshold,
                            double tolerance) {
  std::vector<Family> fams;
  for (const auto& rep : r.tried) fams.push_back(family(rep, d, lib, threshold, tolerance));
  // Reached first, then missed by final error, then screened by bound.
  const auto rank = [](const Family& f) { return f.outcome == "reached" ? 0 : f.outcome == "missed" ? 1 : 2; };
  const auto key = [](const Family& f) { return f.report->screened ? f.report->bound.bound : f.report->evaluation.final_error; };
  std::stable_sort(fams.begin(), fams.end(), [&](const Family& a, const Family& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : key(a) < key(b);
  });

  nlohmann::json families = nlohmann::json::array();
  const SkeletonReport* nearest = nullptr;
  double best = std::numeric_limits<double>::infinity();
  int counts[3] = {0, 0, 0};
  for (const auto& f : fams) {
    ++counts[rank(f)];
    nlohmann::json b = nlohmann::json::array();
    for (const auto& x : f.bounds) b.push_back(to_json(x));
    const Evaluation& ev = f.report->evaluation;
    families.push_back({{"skeleton", f.report->skeleton},
                        {"outcome", f.outcome},
                        {"reason", f.reason},
                        {"final_error", f.report->screened ? nlohmann::json(nullptr) : nlohmann::json(ev.final_error)},
                        {"violation", f.report->screened ? nlohmann::json(nullptr) : nlohmann::json(ev.violation)},
                        {"bounds", b}});
    if (f.report->screened) continue;
    best = std::min(best, ev.final_error);
    if (ev.violation <= tolerance && !ev.subgoals.empty() && (!nearest || ev.final_error < nearest->evaluation.final_error)) nearest = f.report;
  }
  const std::vector<Bound> reach = reach_bounds(d.geometry, q.target);
  const std::vector<Bound> missed =
      nearest && r.solutions.empty() ? nearest_bounds(nearest->evaluation.subgoals.back(), q.target, threshold) : std::vector<Bound>{};
  nlohmann::json target_bounds = nlohmann::json::array();
  for (const auto& b : reach) target_bounds.push_back(to_json(b));
  for (const auto& b : missed) target_bounds.push_back(to_json(b));

  const std::string status = r.stats.status;
  std::string summary;
  if (!r.solutions.empty()) {
    summary = fmt::format("Found {} solution(s): of {} skeleton families, {} reach the target, {} miss it and {} were screened out.", r.solutions.size(),
                          fams.size(), counts[0], counts[1], counts[2]);
  } else if (!reach.empty()) {
    const Bound& b = reach.front();
    summary = fmt::format("No plan: the target is out of reach: {} is {:.3f} m, {:.3f} m beyond the robot's {:.3f} m reach.", b.what, b.value, b.by, b.hi);
  } else if (fams.empty()) {
    summary = fmt::format("No plan: no skeleton was tried (search status {}): from the symbolic start ({}) no operator sequence {}.", status,
                          join(d.task.describe(q.symbolic_init), " "), q.symbolic_goal ? "reaches the symbolic goal" : "applies");
  } else {
    const Family& f = fams.front();
    summary = fmt::format("No plan: the closest of {} skeleton families, {}, {}.", fams.size(), join(f.report->skeleton, "-"), f.reason);
    std::vector<std::string> gaps;
    for (const auto& b : missed) gaps.push_back(fmt::format("{} by {:.3f} ({:.3f} reached, {:.3f} asked)", b.what, b.by, b.lo, b.value));
    if (!gaps.empty()) summary += " The nearest configuration reached misses " + join(gaps, ", ") + ".";
    if (status == "timeout") summary += " The search ran out of time before it could try more.";
  }

  nlohmann::json out{{"summary", summary},
                     {"status", status},
                     {"families", families},
                     {"target_bounds", target_bounds},
                     {"best_final_error", std::isfinite(best) ? nlohmann::json(best) : nlohmann::json(nullptr)},
                     {"error_threshold", threshold},
                     {"nearest", nullptr},
                     {"nearest_skeleton", nullptr}};
  if (nearest) {
    out["nearest"] = configuration_to_json(nearest->evaluation.subgoals.back(), d.geometry);
    out["nearest_skeleton"] = nearest->skeleton;
  }
  return out;
}

}  // namespace lsp::planner
