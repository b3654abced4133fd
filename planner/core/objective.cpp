#include "planner/core/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "common/skills/registry.hpp"
#include "common/skills/skill.hpp"
#include "planner/core/operators/kinematics.hpp"

namespace lsp::planner {
namespace {

double wrap(double a) { return skills::wrap_angle(a); }

using kinematics::hinge;

}  // namespace

double configuration_distance(const double* a, const double* b, int dims) {
  double s = 0.0;
  for (int c = 0; c < dims; ++c) {
    const double diff = is_angle(c) ? angle_diff(b[c], a[c]) : b[c] - a[c];
    s += diff * diff;
  }
  return std::sqrt(s);
}

double angle_diff(double a, double b) { return wrap(a - b); }

namespace {
double angle_or_diff(int c, double a, double b) { return is_angle(c) ? angle_diff(a, b) : a - b; }
}  // namespace

SkeletonObjective::SkeletonObjective(const DomainGeometry& geometry, const SkillLibrary& library, std::vector<std::string> actions,
                                     Eigen::VectorXd x0, Target target, ObjectiveConfig config)
    : geo_(&geometry), actions_(std::move(actions)), x0_(std::move(x0)), target_(std::move(target)), config_(config) {
  const int d = geometry.dims();
  if (x0_.size() != d)
    throw std::invalid_argument("initial configuration has " + std::to_string(x0_.size()) + " entries; domain " + geometry.domain +
                                " needs " + std::to_string(d));
  if (target_.value.size() != d)
    throw std::invalid_argument("target configuration has " + std::to_string(target_.value.size()) + " entries; needs " + std::to_string(d));
  for (int c : target_.scored)
    if (c < 0 || c >= d) throw std::invalid_argument("target scores coordinate " + std::to_string(c) + " outside [0, " + std::to_string(d) + ")");
  if (!(config_.lambda >= 0) || !(config_.violation_weight >= 0))
    throw std::invalid_argument("lambda and violation_weight must be >= 0, got " + std::to_string(config_.lambda) + ", " +
                                std::to_string(config_.violation_weight));

  for (std::size_t k = 0; k < actions_.size(); ++k) {
    StepBinding st;
    st.spec = &geometry.op(actions_[k]);
    st.model = st.spec->model;
    st.skill = &skills::skill_record(st.spec->skill);
    st.ee_behind = st.spec->ee_after == "behind";
    st.side_grasp = st.spec->grasp == "side";
    for (const auto& c : st.spec->constraints) st.flags |= switch_flag(c);
    const std::vector<std::string>& slots = st.model->variables();
    for (std::size_t slot = 0; slot < slots.size(); ++slot) {
      const auto vit = st.spec->vars.find(slots[slot]);
      if (vit == st.spec->vars.end()) continue;
      const std::string& vn = vit->first;
      const VarSpec& vs = vit->second;
      if (vs.kind == VarSpec::Kind::range || vs.kind == VarSpec::Kind::values) {
        Variable v;
        v.name = std::to_string(k) + ":" + actions_[k] + "." + vn;
        v.categorical = vs.kind == VarSpec::Kind::values;
        v.lo = vs.lo;
        v.hi = vs.hi;
        v.values = vs.values;
        st.column[slot] = static_cast<int>(vars_.size());
        st.rule[slot] = SlotRule::free;
        vars_.push_back(std::move(v));
      } else {
        st.rule[slot] = vs.rule == "flush_wall" ? SlotRule::flush_wall : vs.rule == "edge" ? SlotRule::edge : SlotRule::keep;
      }
    }
    const auto it = library.find(st.spec->skill);
    if (it == library.end())
      throw std::invalid_argument("operator " + actions_[k] + " runs skill '" + st.spec->skill + "', which is not in the skill library");
    const store::NamedTT* value = &it->second.tensor("value");
    const int sd = value->grid.dims();
    const int expect = st.skill->state_dims;
    if (sd != expect)
      throw std::invalid_argument("skill " + st.spec->skill + ": value grid has " + std::to_string(sd) + " dimensions; expected " +
                                  std::to_string(expect));
    for (int s = 0; s < st.model->segments(); ++s) {
      st.segments.push_back(static_cast<int>(segments_.size()));
      segments_.push_back({st.spec->skill, value, sd});
      SegmentBox box;
      box.lo.resize(sd);
      box.hi.resize(sd);
      for (int a = 0; a < sd; ++a) {
        box.lo(a) = value->grid.axis(a).lo();
        box.hi(a) = value->grid.axis(a).hi();
      }
      boxes_.push_back(std::move(box));
      seg_continuous_.emplace_back();
      for (int a = 0; a < sd; ++a)
        if (!value->grid.axis(a).is_categorical()) seg_continuous_.back().push_back(a);
    }
    steps_.push_back(std::move(st));
  }
}

double SkeletonObjective::final_error(const double* x) const {
  double e2 = 0.0;
  for (int c : target_.scored) {
    const double diff = is_angle(c) ? angle_diff(x[c], target_.value(c)) : x[c] - target_.value(c);
    e2 += diff * diff;
  }
  return std::sqrt(e2);
}

double SkeletonObjective::box_violation(int seg, const tt::PointBatch& s, Eigen::Index p) const {
  double v = 0.0;
  for (int a : seg_continuous_[seg]) v += hinge(boxes_[seg].lo(a) - s(p, a)) + hinge(s(p, a) - boxes_[seg].hi(a));
  return v;
}

void SkeletonObjective::apply_step(int k, const double* z, double* x, std::vector<tt::PointBatch>& states, Eigen::Index p,
                                   double* violation) const {
  const StepBinding& st = steps_[k];
  st.model->apply(st, geo_->scene, boxes_, z, x, SegmentRows{states, p}, violation);
}

void SkeletonObjective::prepare(ObjectiveWorkspace& ws, int rows) const {
  if (ws.rows == rows && ws.states.size() == segments_.size()) {
    bool same = true;
    for (std::size_t s = 0; s < segments_.size(); ++s) same = same && ws.states[s].cols() == segments_[s].dims;
    if (same) return;
  }
  ws.states.resize(segments_.size());
  ws.folded.assign(segments_.size(), FoldedTt());
  for (std::size_t s = 0; s < segments_.size(); ++s) ws.states[s].setZero(rows, segments_[s].dims);
  ws.violation.setZero(rows);
  ws.error.setZero(rows);
  ws.distance.setZero(rows);
  ws.rows = rows;
}

void SkeletonObjective::evaluate(const tt::PointBatch& z, ObjectiveWorkspace& ws, Eigen::Ref<Eigen::VectorXd> J) const {
  const Eigen::Index n = z.rows();
  if (z.cols() != num_variables())
    throw std::invalid_argument("evaluate: z has " + std::to_string(z.cols()) + " columns; the skeleton has " +
                                std::to_string(num_variables()) + " variables");
  if (J.size() != n) throw std::invalid_argument("evaluate: J has " + std::to_string(J.size()) + " entries; expected " + std::to_string(n));
  prepare(ws, static_cast<int>(n));
  const int d = geo_->dims();
  const bool euclid = config_.path_cost == ObjectiveConfig::PathCost::euclidean;
#pragma omp parallel for schedule(static) if (n >= 512)
  for (Eigen::Index p = 0; p < n; ++p) {
    double x[kDimsTool];
    for (int c = 0; c < d; ++c) x[c] = x0_(c);
    double viol = 0.0, dist = 0.0;
    const double* zr = z.data() + p * z.cols();
    for (int k = 0; k < steps(); ++k) {
      double before[kDimsTool];
      if (euclid) std::copy(x, x + d, before);
      apply_step(k, zr, x, ws.states, p, &viol);
      if (euclid) dist += configuration_distance(before, x, d);
    }
    ws.violation(p) = viol;
    ws.distance(p) = dist;
    ws.error(p) = final_error(x);
  }
  J = -config_.lambda * ws.error;
  if (euclid) J -= ws.distance;
  // One TT batch per varying segment, its constant columns contracted once (FoldedTt); a segment
  // whose skill state does not depend on the decision variables (releasing the hook, a variable-free
  // step) is evaluated at one point.
  for (std::size_t s = 0; s < segments_.size(); ++s) {
    const tt::PointBatch& S = ws.states[s];
    bool constant = n > 1;
    for (Eigen::Index p = 1; p < n && constant; ++p) constant = S.row(p) == S.row(0);
    const auto& tt = *segments_[s].value;
    if (constant) {
      if (!euclid) J.array() += tt.tt.eval(tt.grid, S.topRows(1))(0);
      ws.violation.array() += box_violation(static_cast<int>(s), S, 0);
      continue;
    }
    for (Eigen::Index p = 0; p < n; ++p) ws.violation(p) += box_violation(static_cast<int>(s), S, p);
    if (!euclid) ws.folded[s].add_eval(tt.tt, tt.grid, S, J);
  }
  J -= config_.violation_weight * ws.violation;
}

Evaluation SkeletonObjective::details(const Eigen::VectorXd& z) const {
  if (z.size() != num_variables())
    throw std::invalid_argument("details: z has " + std::to_string(z.size()) + " entries; expected " + std::to_string(num_variables()));
  std::vector<tt::PointBatch> states(segments_.size());
  for (std::size_t s = 0; s < segments_.size(); ++s) states[s].setZero(1, segments_[s].dims);
  Evaluation ev;
  const int d = geo_->dims();
  double x[kDimsTool];
  for (int c = 0; c < d; ++c) x[c] = x0_(c);
  double viol = 0.0;
  double total = 0.0, dist = 0.0;
  for (int k = 0; k < steps(); ++k) {
    double before[kDimsTool];
    std::copy(x, x + d, before);
    const double viol_before = viol;
    apply_step(k, z.data(), x, states, 0, &viol);
    ev.step_violations.push_back(viol - viol_before);
    dist += configuration_distance(before, x, d);
    ev.subgoals.push_back(Eigen::Map<Eigen::VectorXd>(x, d));
    ev.skills.push_back(steps_[k].spec->skill);
    ev.segment_states.emplace_back();
    double v = 0.0;
    for (int s : steps_[k].segments) {
      ev.segment_states.back().push_back(states[s].row(0).transpose());
      const auto& tt = *segments_[s].value;
      v += tt.tt.eval(tt.grid, states[s])(0);
      viol += box_violation(s, states[s], 0);
    }
    ev.values.push_back(v);
    total += v;
  }
  ev.final_error = final_error(x);
  ev.violation = viol;
  const double path = config_.path_cost == ObjectiveConfig::PathCost::euclidean ? -dist : total;
  ev.objective = path - config_.lambda * ev.final_error - config_.violation_weight * viol;
  return ev;
}

void SkeletonObjective::final_configurations(const tt::PointBatch& z, tt::PointBatch& out, std::vector<tt::PointBatch>* states) const {
  if (z.cols() != num_variables()) throw std::invalid_argument("final_configurations: z has the wrong number of columns");
  const int d = geo_->dims();
  out.resize(z.rows(), d);
  std::vector<tt::PointBatch> scratch;
  std::vector<tt::PointBatch>& st = states ? *states : scratch;
  st.resize(segments_.size());
  for (std::size_t s = 0; s < segments_.size(); ++s) st[s].setZero(states ? z.rows() : 1, segments_[s].dims);
  for (Eigen::Index p = 0; p < z.rows(); ++p) {
    double x[kDimsTool];
    for (int c = 0; c < d; ++c) x[c] = x0_(c);
    double viol = 0.0;
    const double* zr = z.data() + p * z.cols();
    for (int k = 0; k < steps(); ++k) apply_step(k, zr, x, st, states ? p : 0, &viol);
    for (int c = 0; c < d; ++c) out(p, c) = x[c];
  }
}

StructuralBound SkeletonObjective::structural_bound(int probes, std::uint64_t seed, int max_combinations) const {
  std::vector<int> cat;
  long combos = 1;
  for (int j = 0; j < num_variables(); ++j)
    if (vars_[j].categorical) {
      cat.push_back(j);
      combos *= static_cast<long>(vars_[j].values.size());
      if (combos > max_combinations) return {};
    }
  probes = std::max(probes, 2);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  tt::PointBatch z(probes, num_variables()), fin;
  std::vector<tt::PointBatch> states, first;
  std::vector<std::vector<bool>> moved(segments_.size());
  for (std::size_t s = 0; s < segments_.size(); ++s) moved[s].assign(segments_[s].dims, false);
  StructuralBound best;
  best.bound = std::numeric_limits<double>::infinity();
  for (long c = 0; c < combos; ++c) {
    long rest = c;
    for (int j : cat) {
      const long n = static_cast<long>(vars_[j].values.size());
      z.col(j).setConstant(vars_[j].values[rest % n]);
      rest /= n;
    }
    for (int j = 0; j < num_variables(); ++j)
      if (!vars_[j].categorical)
        for (int p = 0; p < probes; ++p) z(p, j) = vars_[j].lo + (vars_[j].hi - vars_[j].lo) * u(rng);
    final_configurations(z, fin, &states);
    if (c == 0) first = states;
    for (std::size_t s = 0; s < states.size(); ++s)
      for (int col = 0; col < segments_[s].dims; ++col)
        for (int p = 0; p < probes && !moved[s][col]; ++p) moved[s][col] = std::abs(states[s](p, col) - first[s](0, col)) >= 1e-12;
    double e2 = 0.0;
    std::vector<StructuralBound::Fixed> fixed_coords;
    for (int co : target_.scored) {
      bool fixed = true;
      for (int p = 1; p < probes && fixed; ++p) fixed = std::abs(angle_or_diff(co, fin(p, co), fin(0, co))) < 1e-12;
      if (!fixed) continue;
      const double diff = angle_or_diff(co, fin(0, co), target_.value(co));
      e2 += diff * diff;
      fixed_coords.push_back({co, fin(0, co), target_.value(co)});
    }
    if (std::sqrt(e2) < best.bound) best.bound = std::sqrt(e2), best.fixed = std::move(fixed_coords);
  }
  if (!std::isfinite(best.bound)) return {};
  for (const StepBinding& step : steps_) {
    best.fixed_states.emplace_back();
    for (int s : step.segments) {
      std::vector<bool> fixed(moved[s].size());
      for (std::size_t col = 0; col < fixed.size(); ++col) fixed[col] = !moved[s][col];
      best.fixed_states.back().push_back(std::move(fixed));
    }
  }
  return best;
}

}  // namespace lsp::planner
