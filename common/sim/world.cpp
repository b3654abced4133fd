#include "common/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include "common/base/angles.hpp"

namespace lsp::sim {
namespace {


int id_of(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("sim: the generated model has no '") + name + "'");
  return id;
}

// MuJoCo reports warnings through a global callback; route them to the log once instead of stderr.
void install_warning_handler() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = [](const char* msg) { spdlog::debug("mujoco: {}", msg); }; });
}

Eigen::Matrix3d quat_to_matrix(const double* q) {
  double R[9];
  mju_quat2Mat(R, q);
  Eigen::Matrix3d M;
  M << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  return M;
}

void matrix_to_quat(const Eigen::Matrix3d& M, double* q) {
  double R[9] = {M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2), M(2, 0), M(2, 1), M(2, 2)};
  mju_mat2Quat(q, R);
}

}  // namespace

skills::Pose6 HandPose::pose6() const {
  skills::Pose6 p;
  p << position, 0.0, pitch, yaw;
  return p;
}

HandPose hand_pose_from(const Eigen::Vector3d& position, const Eigen::Matrix3d& R, const HandPose& near) {
  HandPose h;
  h.position = position;
  // Two candidates, the one whose rotation is nearer R wins. (a) The approach axis kept:
  // Rz(y) Ry(p) e_z = (cos y sin p, sin y sin p, cos p) fixes both angles, exactly unless R has a roll,
  // but the yaw is ill-conditioned when the axis is nearly vertical (a top grasp tilted by a little
  // gives any yaw); at vertical the yaw comes from the hand's x axis. (b) R's roll-pitch-yaw with the
  // roll dropped: well-conditioned there, but at a side grasp (|pitch| = pi/2) the yaw hides in the roll.
  const Eigen::Vector3d a = R.col(2);
  const double s = std::hypot(a(0), a(1));
  double ya = 0.0, pa = 0.0;
  if (s < 1e-9) {
    pa = a(2) > 0 ? 0.0 : kPi;
    ya = std::atan2(R(1, 0), R(0, 0));
  } else {
    pa = std::atan2(s, a(2));
    ya = std::atan2(a(1), a(0));
  }
  const Eigen::Vector3d rpy = skills::rpy_of(R);
  // 3 - trace(H^T R) grows with the rotation angle between H and R; H counts as itself or turned a half
  // turn about its approach axis (yaw + pi, -pitch: the pads are alike, the choice between the two is
  // made below), else a candidate a half turn off (the approach one when R's x axis points up, or the
  // roll-dropped one when R's roll is near pi) could lose to one whose approach axis is reversed.
  const auto err1 = [&](double y, double p) { return 3.0 - (skills::rotation_rpy(0.0, p, y).transpose() * R).trace(); };
  const auto err = [&](double y, double p) { return std::min(err1(y, p), err1(y + kPi, -p)); };
  if (err(rpy(2), rpy(1)) < err(ya, pa) - 1e-12) {
    h.yaw = rpy(2);
    h.pitch = rpy(1);
  } else {
    h.yaw = ya;
    h.pitch = pa;
  }
  // The other solution: yaw + pi, -pitch. Keep the one nearer the current joints.
  const double y1 = unwrap_near(h.yaw, near.yaw), y2 = unwrap_near(h.yaw + kPi, near.yaw);
  const double c1 = std::abs(y1 - near.yaw) + std::abs(h.pitch - near.pitch);
  const double c2 = std::abs(y2 - near.yaw) + std::abs(-h.pitch - near.pitch);
  if (c2 < c1) {
    h.yaw = y2;
    h.pitch = -h.pitch;
  } else {
    h.yaw = y1;
  }
  return h;
}

skills::Pose6 nearest_equivalent_grasp(const skills::Pose6& grasp, const HandPose& hand) {
  return hand_pose_from(grasp.head<3>(), skills::rotation_rpy(grasp(3), grasp(4), grasp(5)), hand).pose6();
}

SimWorld::SimWorld(const SceneSpec& spec) : spec_(spec) {
  install_warning_handler();
  const std::string xml = mjcf(spec_);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "lsp_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0) throw std::runtime_error("sim: MuJoCo VFS is full");
  const int i = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char err[1000] = "";
  m_ = mj_loadXML(file, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m_) throw std::runtime_error(std::string("sim: MuJoCo could not load the scene: ") + err);
  d_ = mj_makeData(m_);
  obj_body_ = id_of(m_, mjOBJ_BODY, names::kObject);
  const int oj = m_->body_jntadr[obj_body_];
  obj_qpos_ = m_->jnt_qposadr[oj];
  obj_dof_ = m_->jnt_dofadr[oj];
  obj_geom_ = id_of(m_, mjOBJ_GEOM, "object");
  if (spec_.has_tool) {
    hook_body_ = id_of(m_, mjOBJ_BODY, names::kHook);
    const int tj = m_->body_jntadr[hook_body_];
    tool_qpos_ = m_->jnt_qposadr[tj];
    tool_dof_ = m_->jnt_dofadr[tj];
    hook_geom_[0] = id_of(m_, mjOBJ_GEOM, "hook_handle");
    hook_geom_[1] = id_of(m_, mjOBJ_GEOM, "hook_bar");
  }
  for (int j = 0; j < 5; ++j) {
    const int jid = id_of(m_, mjOBJ_JOINT, names::kHandJoints[j]);
    hand_qpos_[j] = m_->jnt_qposadr[jid];
    hand_dof_[j] = m_->jnt_dofadr[jid];
    act_pos_[j] = id_of(m_, mjOBJ_ACTUATOR, (std::string(names::kHandJoints[j]) + "_pos").c_str());
    act_vel_[j] = id_of(m_, mjOBJ_ACTUATOR, (std::string(names::kHandJoints[j]) + "_vel").c_str());
  }
  for (int f = 0; f < 2; ++f) {
    finger_qpos_[f] = m_->jnt_qposadr[id_of(m_, mjOBJ_JOINT, names::kFingers[f])];
    act_finger_[f] = id_of(m_, mjOBJ_ACTUATOR, names::kFingers[f]);
  }
  pad_geom_[0] = id_of(m_, mjOBJ_GEOM, "pad_left");
  pad_geom_[1] = id_of(m_, mjOBJ_GEOM, "pad_right");
  // The support feet are one geom in the contact tally: each counts as the first of them.
  geom_key_.resize(static_cast<std::size_t>(m_->ngeom));
  const int first_foot = mj_name2id(m_, mjOBJ_GEOM, (std::string(names::kObjectFoot) + "0").c_str());
  for (int g = 0; g < m_->ngeom; ++g) {
    const char* n = mj_id2name(m_, mjOBJ_GEOM, g);
    geom_key_[static_cast<std::size_t>(g)] = (first_foot >= 0 && n && std::string(n).rfind(names::kObjectFoot, 0) == 0) ? first_foot : g;
  }
  mj_forward(m_, d_);
}

SimWorld::~SimWorld() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double SimWorld::time() const { return d_->time; }

void SimWorld::set_object_pose(const skills::Pose6& p) {
  double* q = d_->qpos + obj_qpos_;
  q[0] = p(0), q[1] = p(1), q[2] = p(2);
  matrix_to_quat(skills::rotation_rpy(p(3), p(4), p(5)), q + 3);
  for (int k = 0; k < 6; ++k) d_->qvel[obj_dof_ + k] = 0.0;
  mj_forward(m_, d_);
}

void SimWorld::set_tool_pose(const Eigen::Vector3d& t) {
  if (tool_qpos_ < 0) throw std::invalid_argument("sim: the scene has no hook");
  double* q = d_->qpos + tool_qpos_;
  q[0] = t(0), q[1] = t(1), q[2] = spec_.table_z;
  matrix_to_quat(skills::rotation_rpy(0, 0, t(2)), q + 3);
  for (int k = 0; k < 6; ++k) d_->qvel[tool_dof_ + k] = 0.0;
  mj_forward(m_, d_);
}

void SimWorld::set_hand(const HandPose& h, double opening) {
  const double q[5] = {h.position(0), h.position(1), h.position(2), h.yaw, h.pitch};
  for (int j = 0; j < 5; ++j) {
    d_->qpos[hand_qpos_[j]] = q[j];
    d_->qvel[hand_dof_[j]] = 0.0;
    d_->ctrl[act_pos_[j]] = q[j];
    d_->ctrl[act_vel_[j]] = 0.0;
  }
  for (int f = 0; f < 2; ++f) {
    d_->qpos[finger_qpos_[f]] = opening;
    d_->ctrl[act_finger_[f]] = finger_target(opening);
  }
  mj_forward(m_, d_);
}

skills::Pose6 SimWorld::object_pose() const {
  const double* q = d_->qpos + obj_qpos_;
  skills::Pose6 p;
  p.head<3>() << q[0], q[1], q[2];
  p.tail<3>() = skills::rpy_of(quat_to_matrix(q + 3));
  return p;
}

Eigen::Vector3d SimWorld::tool_pose() const {
  if (tool_qpos_ < 0) return Eigen::Vector3d::Zero();
  const double* q = d_->qpos + tool_qpos_;
  const Eigen::Matrix3d R = quat_to_matrix(q + 3);
  return {q[0], q[1], std::atan2(R(1, 0), R(0, 0))};
}

skills::Pose6 SimWorld::tool_pose6() const {
  if (tool_qpos_ < 0) return skills::Pose6::Zero();
  const double* q = d_->qpos + tool_qpos_;
  skills::Pose6 p;
  p.head<3>() << q[0], q[1], q[2];
  p.tail<3>() = skills::rpy_of(quat_to_matrix(q + 3));
  return p;
}

HandPose SimWorld::hand() const {
  HandPose h;
  h.position << d_->qpos[hand_qpos_[0]], d_->qpos[hand_qpos_[1]], d_->qpos[hand_qpos_[2]];
  h.yaw = d_->qpos[hand_qpos_[3]];
  h.pitch = d_->qpos[hand_qpos_[4]];
  return h;
}

double SimWorld::finger_opening() const { return 0.5 * (d_->qpos[finger_qpos_[0]] + d_->qpos[finger_qpos_[1]]); }

double SimWorld::object_speed() const {
  const double* v = d_->qvel + obj_dof_;
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

namespace {
bool touching(const mjData* d, int g1, int g2) {
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& k = d->contact[c];
    if (((k.geom1 == g1 && k.geom2 == g2) || (k.geom1 == g2 && k.geom2 == g1)) && k.dist < 1e-3) return true;
  }
  return false;
}
}  // namespace

namespace {
// Lowest and highest corner z of the box geoms of one body.
Eigen::Vector2d z_extent(const mjModel* m, const mjData* d, int body) {
  Eigen::Vector2d e(1e300, -1e300);
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_BOX) continue;
    // |R_z . size| summed over the axes: the half height of the box in world z.
    const double* R = d->geom_xmat + 9 * g;
    const double* h = m->geom_size + 3 * g;
    const double half = std::abs(R[6]) * h[0] + std::abs(R[7]) * h[1] + std::abs(R[8]) * h[2];
    e(0) = std::min(e(0), d->geom_xpos[3 * g + 2] - half);
    e(1) = std::max(e(1), d->geom_xpos[3 * g + 2] + half);
  }
  return e;
}
}  // namespace

Eigen::Vector2d SimWorld::object_z_extent() const { return z_extent(m_, d_, obj_body_); }

Eigen::Vector2d SimWorld::hook_z_extent() const {
  if (hook_body_ < 0) return {spec_.table_z, spec_.table_z};
  return z_extent(m_, d_, hook_body_);
}

bool SimWorld::pads_touch_object() const { return touching(d_, pad_geom_[0], obj_geom_) || touching(d_, pad_geom_[1], obj_geom_); }

bool SimWorld::pads_touch_hook() const {
  if (hook_geom_[0] < 0) return false;
  for (int h : hook_geom_)
    for (int p : pad_geom_)
      if (touching(d_, p, h)) return true;
  return false;
}

void SimWorld::command_hand(const HandPose& target, const Eigen::Matrix<double, 5, 1>& velocity) {
  const PhysicsSpec& ph = spec_.physics;
  Eigen::Vector3d p = target.position;
  Eigen::Vector3d v = velocity.head<3>();
  // Reach disc around the base (planar), then the workspace box.
  clipped_ = Clipped{};
  const double dx = p(0) - spec_.base_x, dy = p(1) - spec_.base_y, r = std::hypot(dx, dy);
  if (r > spec_.reach) {
    p(0) = spec_.base_x + dx * spec_.reach / r;
    p(1) = spec_.base_y + dy * spec_.reach / r;
    clipped_.reach = true;
  }
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(p(i), spec_.hand_lo(i), spec_.hand_hi(i));
    clipped_.box = clipped_.box || c != p(i);
    p(i) = c;
  }
  const double speed = v.norm();
  if (speed > ph.max_speed) v *= ph.max_speed / speed, clipped_.speed = true;
  clipped_.rate = std::abs(velocity(3)) > ph.max_rate || std::abs(velocity(4)) > ph.max_rate;
  const double q[5] = {p(0), p(1), p(2), target.yaw, target.pitch};
  const double qd[5] = {v(0), v(1), v(2), std::clamp(velocity(3), -ph.max_rate, ph.max_rate), std::clamp(velocity(4), -ph.max_rate, ph.max_rate)};
  for (int j = 0; j < 5; ++j) {
    d_->ctrl[act_pos_[j]] = q[j];
    d_->ctrl[act_vel_[j]] = qd[j];
  }
}

double SimWorld::finger_target(double opening) const {
  const double o = std::clamp(opening, 0.0, spec_.physics.finger_open_m);
  // Closing: the servo's target lies grip_force / gain inside the closed position, so that it presses
  // with its whole force limit at any opening. With target 0 a pad held by something q thick pressed
  // with gain q only: 20 N on the hook's 0.02 m handle instead of the 30 N of grip_force.
  return o > 0.0 ? o : -spec_.physics.grip_force_n / kFingerServoGain;
}

void SimWorld::command_gripper(double opening) {
  const double o = finger_target(opening);
  for (int f = 0; f < 2; ++f) d_->ctrl[act_finger_[f]] = o;
}

void SimWorld::set_object_force(const Eigen::Vector3d& f) {
  for (int i = 0; i < 3; ++i) d_->xfrc_applied[6 * obj_body_ + i] = f(i);
}

void SimWorld::step(int n) {
  for (int s = 0; s < n; ++s) {
    // Gravity compensation of the hand's links (the arm's controller does this on the robot): the bias
    // force of the last forward pass, on the hand's own joints only.
    for (int j = 0; j < 5; ++j) d_->qfrc_applied[hand_dof_[j]] = d_->qfrc_bias[hand_dof_[j]];
    mj_step(m_, d_);
  }
}

void SimWorld::scale_friction(double k) {
  if (!(k > 0) || !std::isfinite(k)) throw std::invalid_argument("friction_scale: must be finite and > 0");
  for (int i = 0; i < m_->npair; ++i)
    for (int c = 0; c < 3; ++c) m_->pair_friction[5 * i + c] *= k;
}

void SimWorld::scale_mass(double k) {
  if (!(k > 0) || !std::isfinite(k)) throw std::invalid_argument("mass_scale: must be finite and > 0");
  for (int b : {obj_body_, hook_body_}) {
    if (b < 0) continue;
    m_->body_mass[b] *= k;
    for (int c = 0; c < 3; ++c) m_->body_inertia[3 * b + c] *= k;
  }
  mj_setConst(m_, d_);
  mj_forward(m_, d_);
}

void SimWorld::touching_geom_pairs(std::vector<GeomPair>& out) const {
  out.clear();
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& k = d_->contact[c];
    if (k.dist >= 1e-3) continue;
    const int a = geom_key_[k.geom1], b = geom_key_[k.geom2];
    const GeomPair p{std::min(a, b), std::max(a, b)};
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
}

std::string SimWorld::pair_name(const GeomPair& p) const {
  const auto named = [&](int g) {
    const char* n = mj_id2name(m_, mjOBJ_GEOM, g);
    const std::string s = n ? n : "?";
    return s.rfind(names::kObjectFoot, 0) == 0 ? std::string(names::kObjectFoot) : s;
  };
  return named(p.first) + "|" + named(p.second);
}

std::vector<std::string> SimWorld::touching_pairs() const {
  std::vector<GeomPair> ids;
  touching_geom_pairs(ids);
  std::vector<std::string> out;
  for (const GeomPair& p : ids) out.push_back(pair_name(p));
  return out;
}

double SimWorld::deepest_penetration() const {
  double deepest = 0.0;
  for (int c = 0; c < d_->ncon; ++c) deepest = std::max(deepest, -d_->contact[c].dist);
  return deepest;
}

bool SimWorld::object_over_table() const {
  const skills::Pose6 o = object_pose();
  const Eigen::Vector3d ext = 0.5 * (skills::rotation_rpy(o(3), o(4), o(5)).cwiseAbs() * spec_.object_size);
  const bool inside = o(0) - ext(0) >= spec_.table_x_lo && o(0) + ext(0) <= spec_.table_x_hi && o(1) - ext(1) >= spec_.table_y_lo &&
                      o(1) + ext(1) <= spec_.table_y_hi;
  return inside && (!spec_.has_wall || o(1) + ext(1) <= spec_.wall_y + 1e-9);
}

bool SimWorld::hand_within_reach() const {
  const Eigen::Vector3d p = hand().position;
  for (int i = 0; i < 3; ++i)
    if (p(i) < spec_.hand_lo(i) || p(i) > spec_.hand_hi(i)) return false;
  return std::hypot(p(0) - spec_.base_x, p(1) - spec_.base_y) <= spec_.reach;
}

std::string SimWorld::fault() const {
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) return "non-finite position (the simulation diverged)";
  for (int i = 0; i < m_->nv; ++i)
    if (!std::isfinite(d_->qvel[i]) || std::abs(d_->qvel[i]) > 1e3) return "runaway velocity (the simulation diverged)";
  if (d_->warning[mjWARN_BADQACC].number > 0) return "MuJoCo reported a bad acceleration and reset the state";
  const skills::Pose6 o = object_pose();
  if (std::abs(o(0)) > 5 || std::abs(o(1)) > 5 || o(2) < spec_.table_z - 1.0 || o(2) > spec_.table_z + 5) return "object out of the world";
  return "";
}

}  // namespace lsp::sim
