#include "planner/core/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "common/skills/frames.hpp"
#include "common/skills/pivot.hpp"
#include "common/skills/skill.hpp"

namespace lsp::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = 0.5 * kPi;

double wrap(double a) { return skills::wrap_angle(a); }

// Half extents of a box of full size `size` along the world axes for orientation (roll, pitch, yaw).
Eigen::Vector3d half_extents(const Eigen::Vector3d& size, double roll, double pitch, double yaw) {
  if (roll == 0.0 && pitch == 0.0) {  // flat on the table: one sin/cos instead of a rotation matrix
    const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
    return {0.5 * (c * size(0) + s * size(1)), 0.5 * (s * size(0) + c * size(1)), 0.5 * size(2)};
  }
  const Eigen::Matrix3d R = skills::rotation_rpy(roll, pitch, yaw);
  return 0.5 * (R.cwiseAbs() * size);
}

// Pose in frame (skills::se3_in_frame); when neither has roll or pitch the relative pose is planar, so
// the SE(2) map of frames.hpp plus the height difference gives the same result with 2 sin/cos and no atan2.
skills::Pose6 pose_in_frame(const skills::Pose6& pose, const skills::Pose6& frame) {
  if (pose(3) == 0.0 && pose(4) == 0.0 && frame(3) == 0.0 && frame(4) == 0.0) {
    const Eigen::Vector3d r = skills::se2_in_frame(Eigen::Vector3d(pose(0), pose(1), pose(5)), Eigen::Vector3d(frame(0), frame(1), frame(5)));
    skills::Pose6 out;
    out << r(0), r(1), pose(2) - frame(2), 0.0, 0.0, r(2);
    return out;
  }
  return skills::se3_in_frame(pose, frame);
}

double hinge(double v) { return v > 0.0 ? v : 0.0; }

double reach_violation(const Scene& s, double x, double y) {
  const double dx = x - s.base_x, dy = y - s.base_y;
  return hinge(std::sqrt(dx * dx + dy * dy) - s.reach);
}

double table_violation(const Scene& s, double x, double y) {
  return hinge(s.table_x_lo - x) + hinge(x - s.table_x_hi) + hinge(s.table_y_lo - y) + hinge(y - s.table_y_hi);
}

// Slot names per kind, in slot order.
std::vector<std::string> slot_names(OperatorKind k) {
  switch (k) {
    case OperatorKind::planar: return {"x", "y", "yaw"};
    case OperatorKind::pivot: return {"beta_goal"};
    case OperatorKind::grasp_carry: return {"x", "y", "z", "yaw"};
    case OperatorKind::tool_grasp: return {"s"};
    case OperatorKind::tool_place: return {"angle"};
    case OperatorKind::tool_pull: return {"distance"};
    case OperatorKind::tool_release: return {};
  }
  return {};
}

skills::Pose6 pose6(const double* p) {
  skills::Pose6 out;
  for (int i = 0; i < 6; ++i) out(i) = p[i];
  return out;
}

void set_pose(double* dst, const skills::Pose6& p) {
  for (int i = 0; i < 6; ++i) dst[i] = p(i);
}

// Number of segments (skill evaluations) of an operator kind: a pick has an approach and a carry.
int segment_count(OperatorKind k) { return k == OperatorKind::grasp_carry ? 2 : 1; }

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
    Step st;
    st.spec = &geometry.op(actions_[k]);
    st.kind = st.spec->kind;
    st.push = st.spec->skill == "push";
    st.ee_behind = st.spec->ee_after == "behind";
    st.side_grasp = st.spec->grasp == "side";
    for (const auto& c : st.spec->constraints)
      st.flags |= c == "on_table" ? kOnTable : c == "clear_wall" ? kClearWall : c == "flush_wall" ? kFlushWallC
                : c == "overhang" ? kOverhang : c == "reach" ? kReach : kToolOnTable;
    const std::vector<std::string> slots = slot_names(st.kind);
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
        st.rule[slot] = kFree;
        vars_.push_back(std::move(v));
      } else {
        st.rule[slot] = vs.rule == "flush_wall" ? kFlushWall : vs.rule == "edge" ? kEdge : kKeep;
      }
    }
    const auto it = library.find(st.spec->skill);
    if (it == library.end())
      throw std::invalid_argument("operator " + actions_[k] + " runs skill '" + st.spec->skill + "', which is not in the skill library");
    const store::NamedTT* value = &it->second.tensor("value");
    const int sd = value->grid.dims();
    const int expect = st.spec->skill == "push" ? 6 : st.spec->skill == "pivot" ? 2 : st.spec->skill == "pull" ? 3 : 6;
    if (sd != expect)
      throw std::invalid_argument("skill " + st.spec->skill + ": value grid has " + std::to_string(sd) + " dimensions; expected " +
                                  std::to_string(expect));
    for (int s = 0; s < segment_count(st.kind); ++s) {
      st.segments.push_back(static_cast<int>(segments_.size()));
      segments_.push_back({st.spec->skill, value, sd});
      Eigen::VectorXd lo(sd), hi(sd);
      for (int a = 0; a < sd; ++a) {
        lo(a) = value->grid.axis(a).lo();
        hi(a) = value->grid.axis(a).hi();
      }
      seg_lo_.push_back(lo);
      seg_hi_.push_back(hi);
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
  for (int a : seg_continuous_[seg]) v += hinge(seg_lo_[seg](a) - s(p, a)) + hinge(s(p, a) - seg_hi_[seg](a));
  return v;
}

void SkeletonObjective::apply_step(int k, const double* z, double* x, std::vector<tt::PointBatch>& states, Eigen::Index p,
                                   double* violation) const {
  const Step& st = steps_[k];
  const Scene& sc = geo_->scene;
  auto var = [&](int slot, double keep) {
    const int c = st.column[slot];
    return c >= 0 ? z[c] : keep;
  };
  auto has = [&](Flag f) { return (st.flags & f) != 0; };
  double viol = 0.0;
  const Eigen::Vector3d& size = sc.object_size;

  switch (st.kind) {
    case OperatorKind::planar: {
      const Eigen::Vector3d start(x[kOx], x[kOy], x[kOyaw]);
      const double yaw = wrap(var(2, x[kOyaw]));
      const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], yaw);
      double gx = var(0, x[kOx]);
      double gy = var(1, x[kOy]);
      if (st.rule[0] == kEdge) gx = sc.edge_x - ext(0) + sc.edge_overhang;
      if (st.rule[1] == kFlushWall) gy = sc.wall_y - ext(1);
      const Eigen::Vector3d goal(gx, gy, yaw);
      if (has(kOnTable)) viol += table_violation(sc, gx, gy);
      if (has(kClearWall)) viol += hinge(gy + ext(1) + sc.wall_clearance - sc.wall_y);
      tt::PointBatch& S = states[st.segments[0]];
      const Eigen::Vector3d rel = skills::se2_in_frame(start, goal);
      S(p, 0) = rel(0), S(p, 1) = rel(1), S(p, 2) = rel(2);
      if (st.push) {
        // Pusher contact from the end effector, in the start slider frame: the face it is behind,
        // its gap and position along that face, clamped into the trained box (getting there is a
        // free-space move that no skill value covers).
        const Eigen::Vector3d r = skills::se2_in_frame(Eigen::Vector3d(x[kEx], x[kEy], 0.0), start);
        int face = 0;
        double best = -1e300;
        for (int f = 0; f < 4; ++f) {
          const double a = f * kHalfPi;
          const double behind = -(r(0) * std::cos(a) + r(1) * std::sin(a));
          if (behind > best) best = behind, face = f;
        }
        const double a = face * kHalfPi;
        const double px = r(0) * std::cos(a) + r(1) * std::sin(a);
        const double py = -r(0) * std::sin(a) + r(1) * std::cos(a);
        const double h = (face % 2 == 0) ? 0.5 * size(0) : 0.5 * size(1);
        const int sg = st.segments[0];
        S(p, 3) = std::clamp(-px - h - sc.pusher_radius, seg_lo_[sg](3), seg_hi_[sg](3));
        S(p, 4) = std::clamp(py, seg_lo_[sg](4), seg_hi_[sg](4));
        S(p, 5) = face;
      }
      x[kOx] = gx, x[kOy] = gy, x[kOyaw] = yaw;
      x[kOz] = sc.table_z + ext(2);
      if (st.ee_behind) {
        // The pusher ends on the face whose push direction best matches the displacement.
        const double dx = gx - start(0), dy = gy - start(1);
        int face = 0;
        double best = -1e300;
        for (int f = 0; f < 4; ++f) {
          const double a = yaw + f * kHalfPi;
          const double along = dx * std::cos(a) + dy * std::sin(a);
          if (along > best) best = along, face = f;
        }
        const double a = yaw + face * kHalfPi;
        const double h = ((face % 2 == 0) ? 0.5 * size(0) : 0.5 * size(1)) + sc.pusher_radius;
        x[kEx] = gx - h * std::cos(a), x[kEy] = gy - h * std::sin(a), x[kEz] = x[kOz];
      } else {
        x[kEx] = gx, x[kEy] = gy, x[kEz] = x[kOz] + ext(2);
      }
      x[kEroll] = 0.0, x[kEpitch] = 0.0, x[kEyaw] = yaw;
      break;
    }
    case OperatorKind::pivot: {
      const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
      // Quarter turn of the yaw the box was pushed to: which face is against the wall.
      const double q = x[kOyaw] / kHalfPi;
      const double qr = std::round(q);
      int quad = static_cast<int>(qr) % 4;
      if (quad < 0) quad += 4;
      if (has(kFlushWallC)) viol += std::abs(x[kOy] - (sc.wall_y - ext(1))) + std::abs(q - qr) * kHalfPi;
      const double beta = var(0, kHalfPi);
      // World rotation Rx(beta) (top tips away from the wall) left-multiplying Rz(yaw) of a flat box,
      // written back in roll-pitch-yaw for the four flush yaws: Rx(b) Rz(k pi/2) = Rz(k pi/2) R(axis_k, b).
      switch (quad) {
        case 0: x[kOroll] += beta; break;
        case 1: x[kOpitch] -= beta; break;
        case 2: x[kOroll] -= beta; break;
        default: x[kOpitch] += beta; break;
      }
      const Eigen::Vector2d c = skills::pivot_box_centre(beta, ext(1), ext(2));
      x[kOy] = sc.wall_y - c(0);
      x[kOz] = sc.table_z + c(1);
      tt::PointBatch& S = states[st.segments[0]];
      S(p, 0) = 0.0;  // a box on its face: beta = 0
      S(p, 1) = beta;
      const Eigen::Vector3d next = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
      x[kEx] = x[kOx], x[kEy] = x[kOy], x[kEz] = x[kOz] + next(2);
      x[kEroll] = 0.0, x[kEpitch] = 0.0, x[kEyaw] = x[kOyaw];
      break;
    }
    case OperatorKind::grasp_carry: {
      const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
      if (has(kOverhang)) viol += hinge(sc.edge_x + sc.min_overhang - (x[kOx] + ext(0)));
      if (has(kReach)) viol += reach_violation(sc, x[kOx], x[kOy]);
      skills::Pose6 G;
      if (st.side_grasp) {
        G << x[kOx] + ext(0), x[kOy], x[kOz], 0.0, sc.side_pitch, 0.0;
      } else {
        G << x[kOx], x[kOy], x[kOz] + ext(2), 0.0, 0.0, x[kOyaw];
      }
      const skills::Pose6 ee0 = pose6(x + kEx);
      const skills::Pose6 approach = pose_in_frame(ee0, G);
      // Carry: the grasp moves rigidly with the object, which translates and turns about the vertical.
      const double gx = var(0, x[kOx]), gy = var(1, x[kOy]), gz = var(2, x[kOz]);
      const double yaw = wrap(var(3, x[kOyaw]));
      const double dyaw = angle_diff(yaw, x[kOyaw]);
      const double c = std::cos(dyaw), s = std::sin(dyaw);
      const double ox = G(0) - x[kOx], oy = G(1) - x[kOy], oz = G(2) - x[kOz];
      skills::Pose6 GT;
      GT << gx + c * ox - s * oy, gy + s * ox + c * oy, gz + oz, G(3), G(4), wrap(G(5) + dyaw);
      const skills::Pose6 carry = pose_in_frame(G, GT);
      if (has(kReach)) viol += reach_violation(sc, GT(0), GT(1));
      for (int i = 0; i < 6; ++i) {
        states[st.segments[0]](p, i) = approach(i);
        states[st.segments[1]](p, i) = carry(i);
      }
      x[kOx] = gx, x[kOy] = gy, x[kOz] = gz, x[kOyaw] = yaw;
      set_pose(x + kEx, GT);
      break;
    }
    case OperatorKind::tool_grasp: {
      const double sgrip = var(0, 0.5 * sc.hook_handle);
      skills::Pose6 G;
      G << x[kTx] + sgrip * std::cos(x[kTyaw]), x[kTy] + sgrip * std::sin(x[kTyaw]), sc.table_z + sc.hook_height, 0.0, 0.0, x[kTyaw];
      if (has(kReach)) viol += reach_violation(sc, G(0), G(1));
      const skills::Pose6 approach = pose_in_frame(pose6(x + kEx), G);
      for (int i = 0; i < 6; ++i) states[st.segments[0]](p, i) = approach(i);
      set_pose(x + kEx, G);
      break;
    }
    case OperatorKind::tool_place: {
      // The grasp offset along the handle is rigid while the hook is held: recover it.
      const double sgrip = (x[kEx] - x[kTx]) * std::cos(x[kTyaw]) + (x[kEy] - x[kTy]) * std::sin(x[kTyaw]);
      const double phi = var(0, 0.0);
      const double radial = std::atan2(sc.base_y - x[kOy], sc.base_x - x[kOx]);
      const double tyaw = wrap(radial + phi);
      const double ux = std::cos(tyaw), uy = std::sin(tyaw);
      const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
      // The handle runs from the bar's corner towards the robot (tool +x = pulling direction); the
      // block sits in the inner corner of the L, against the bar: tool-frame (d, bar / 2).
      const double d = std::abs(ux) * ext(0) + std::abs(uy) * ext(1) + 0.5 * sc.hook_thickness;
      const double bx = d, by = 0.5 * sc.hook_bar;
      const double tx = x[kOx] - (ux * bx - uy * by), ty = x[kOy] - (uy * bx + ux * by);
      skills::Pose6 ET;
      ET << tx + sgrip * ux, ty + sgrip * uy, sc.table_z + sc.hook_height, 0.0, 0.0, tyaw;
      if (has(kReach)) viol += reach_violation(sc, ET(0), ET(1));
      if (has(kToolOnTable)) viol += table_violation(sc, tx, ty);
      const skills::Pose6 place = pose_in_frame(pose6(x + kEx), ET);
      for (int i = 0; i < 6; ++i) states[st.segments[0]](p, i) = place(i);
      x[kTx] = tx, x[kTy] = ty, x[kTyaw] = tyaw;
      set_pose(x + kEx, ET);
      break;
    }
    case OperatorKind::tool_pull: {
      const double dist = var(0, 0.0);
      const double ux = std::cos(x[kTyaw]), uy = std::sin(x[kTyaw]);
      const Eigen::Vector3d start(x[kTx], x[kTy], x[kTyaw]);
      const Eigen::Vector3d goal(x[kTx] + dist * ux, x[kTy] + dist * uy, x[kTyaw]);
      const Eigen::Vector3d rel = skills::se2_in_frame(start, goal);
      for (int i = 0; i < 3; ++i) states[st.segments[0]](p, i) = rel(i);
      x[kTx] = goal(0), x[kTy] = goal(1);
      x[kOx] += dist * ux, x[kOy] += dist * uy;
      x[kEx] += dist * ux, x[kEy] += dist * uy;
      if (has(kOnTable)) viol += table_violation(sc, x[kOx], x[kOy]);
      break;
    }
    case OperatorKind::tool_release: {
      skills::Pose6 ET = pose6(x + kEx);
      ET(2) += sc.release_lift;
      const skills::Pose6 place = pose_in_frame(pose6(x + kEx), ET);
      for (int i = 0; i < 6; ++i) states[st.segments[0]](p, i) = place(i);
      set_pose(x + kEx, ET);
      break;
    }
  }
  *violation += viol;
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

void SkeletonObjective::final_configurations(const tt::PointBatch& z, tt::PointBatch& out) const {
  if (z.cols() != num_variables()) throw std::invalid_argument("final_configurations: z has the wrong number of columns");
  const int d = geo_->dims();
  out.resize(z.rows(), d);
  std::vector<tt::PointBatch> states(segments_.size());
  for (std::size_t s = 0; s < segments_.size(); ++s) states[s].setZero(1, segments_[s].dims);
  for (Eigen::Index p = 0; p < z.rows(); ++p) {
    double x[kDimsTool];
    for (int c = 0; c < d; ++c) x[c] = x0_(c);
    double viol = 0.0;
    const double* zr = z.data() + p * z.cols();
    for (int k = 0; k < steps(); ++k) apply_step(k, zr, x, states, 0, &viol);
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
    final_configurations(z, fin);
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
  return best;
}

}  // namespace lsp::planner
