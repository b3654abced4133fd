#pragma once
// SimWorld: one MuJoCo simulation of a SceneSpec (model loaded from the generated MJCF through MuJoCo's
// in-memory file system), with what execution needs: set and observe the object, hook and hand poses,
// command the hand (pose target plus feed-forward velocity, clipped to the workspace, the reach disc and
// the speed limits) and the gripper, apply an external force to the object, scale frictions and
// masses (model mismatch), and tell whether the simulation is still sound. Not thread-safe; one per
// thread (each has its own mjModel, so perturbations do not leak between runs).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/sim/scene.hpp"
#include "common/skills/frames.hpp"

struct mjModel_;
struct mjData_;

namespace lsp::sim {

/// The hand's five joint coordinates: grasp point (m) and yaw, pitch (rad); its orientation is
/// Rz(yaw) Ry(pitch) (roll is always 0: pose (x, y, z, 0, pitch, yaw)).
struct HandPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double pitch = 0.0;
  skills::Pose6 pose6() const;
};

/// The hand pose whose orientation is closest to rotation R among those the hand can take (no roll),
/// with yaw and pitch chosen continuous with `near` (the two solutions differ by a half turn of yaw).
HandPose hand_pose_from(const Eigen::Vector3d& position, const Eigen::Matrix3d& R, const HandPose& near);

/// The grasp pose as the hand takes it from `hand`: of the grasp and the same grasp turned a half turn
/// about its approach axis (the hand's z; the two pads are alike), the one nearer the hand's joints
/// (hand_pose_from), so a pick never turns the hand half round for nothing.
skills::Pose6 nearest_equivalent_grasp(const skills::Pose6& grasp, const HandPose& hand);

/// Finger opening below which the pads count as closed (a pusher), m: far below the thinnest thing
/// they grip (the hook's 0.02 m handle gives 0.01 per finger).
inline constexpr double kHeldOpening = 1e-3;

class SimWorld {
 public:
  /// Throws std::runtime_error with MuJoCo's message when the model does not load.
  explicit SimWorld(const SceneSpec& spec);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  const SceneSpec& spec() const { return spec_; }
  double time() const;

  /// Places things (velocities zeroed); call before stepping.
  void set_object_pose(const skills::Pose6& pose);
  void set_tool_pose(const Eigen::Vector3d& xy_yaw);
  void set_hand(const HandPose& pose, double opening_m);

  skills::Pose6 object_pose() const;
  /// Hook corner (x, y) and yaw.
  Eigen::Vector3d tool_pose() const;
  /// The hook's full pose (x, y, z, roll, pitch, yaw), its corner at the table's height when it lies flat.
  skills::Pose6 tool_pose6() const;
  HandPose hand() const;
  /// Opening of each finger from the grasp point, m.
  double finger_opening() const;
  /// Object linear speed, m/s.
  double object_speed() const;
  /// Lowest and highest points of the object's / the hook's boxes, m (world z).
  Eigen::Vector2d object_z_extent() const;
  Eigen::Vector2d hook_z_extent() const;
  /// Whether a finger pad touches the object / the hook.
  bool pads_touch_object() const;
  bool pads_touch_hook() const;
  /// Whether the pads hold the object / the hook: they touch it and stand apart on it (closed pads
  /// touching it only push it).
  bool holds_object() const { return finger_opening() >= kHeldOpening && pads_touch_object(); }
  bool holds_hook() const { return finger_opening() >= kHeldOpening && pads_touch_hook(); }

  /// Hand target and feed-forward velocity (x, y, z m/s, yaw, pitch rad/s), clipped to the workspace,
  /// the reach disc and max_speed / max_rate.
  void command_hand(const HandPose& target, const Eigen::Matrix<double, 5, 1>& velocity = Eigen::Matrix<double, 5, 1>::Zero());
  /// What the last command_hand clipped: the target's position to the reach disc or the workspace
  /// box, its feed-forward speed or rate to the limits.
  struct Clipped {
    bool reach = false, box = false, speed = false, rate = false;
  };
  const Clipped& last_clipped() const { return clipped_; }
  /// Finger target opening, m in [0, finger_open]; 0 squeezes with grip_force whatever is held.
  void command_gripper(double opening_m);
  /// External force on the object's centre, N (world frame); zero to stop.
  void set_object_force(const Eigen::Vector3d& force_n);

  /// Advances n physics steps (timestep each), gravity of the hand compensated.
  void step(int n = 1);

  /// Model mismatch: multiplies every contact friction / the object's (and hook's) mass and inertia.
  void scale_friction(double factor);
  void scale_mass(double factor);

  /// The geom pairs touching now (within 1 mm), as "a|b" with the names in the model's order (e.g.
  /// "object|table", "object|pad_left"; the support feet are "object_foot").
  std::vector<std::string> touching_pairs() const;
  /// The same pairs as geom ids, lower first, every support foot as the first one, into `out`
  /// (cleared; no allocation once it has grown: for tallying every control period). pair_name names one.
  using GeomPair = std::pair<int, int>;
  void touching_geom_pairs(std::vector<GeomPair>& out) const;
  std::string pair_name(const GeomPair& p) const;
  /// Deepest penetration among the current contacts, m (0 when none overlaps).
  double deepest_penetration() const;
  /// Whether the object's box lies over the table top (its footprint inside the table's extent and on
  /// the free side of the wall).
  bool object_over_table() const;
  /// Whether the hand's grasp point is inside the workspace box and the reach disc.
  bool hand_within_reach() const;

  /// "" while sound; otherwise why not (non-finite state, solver blow-up, object out of the world).
  std::string fault() const;

  const mjModel_* model() const { return m_; }
  const mjData_* data() const { return d_; }

 private:
  /// The finger servos' target for an opening (see command_gripper).
  double finger_target(double opening_m) const;

  SceneSpec spec_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  int obj_qpos_ = 0, obj_dof_ = 0, tool_qpos_ = -1, tool_dof_ = -1;
  int hand_qpos_[5] = {}, hand_dof_[5] = {}, finger_qpos_[2] = {};
  int act_pos_[5] = {}, act_vel_[5] = {}, act_finger_[2] = {};
  Clipped clipped_;
  std::vector<int> geom_key_;  // per geom: itself, or the first support foot for every foot
  int obj_body_ = 0, hook_body_ = -1, obj_geom_ = 0, pad_geom_[2] = {}, hook_geom_[2] = {-1, -1};
};

}  // namespace lsp::sim
