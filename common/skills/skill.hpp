#pragma once
// Skill: a discrete-time MDP that regulates its own state to the origin of its frame (pivot: to its
// goal angle), with batched dynamics, reward (paper Eq. 10-11) and success test. The trainer learns a
// TT value/advantage over its grids; the planner rebuilds it from the stored parameters() to verify plans.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/base/angles.hpp"
#include "common/skills/parameters.hpp"
#include "common/tt/grid.hpp"

namespace lsp::skills {

/// Batch of booleans, one per point.
using BoolArray = Eigen::Array<bool, Eigen::Dynamic, 1>;


/// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

class Skill {
 public:
  virtual ~Skill();

  virtual const std::string& name() const { return name_; }
  /// Named state axes with bounds and training resolution; categorical where discrete.
  virtual const tt::Grid& state_grid() const { return state_grid_; }
  virtual const tt::Grid& action_grid() const { return action_grid_; }

  /// One time step of dt for each row: x_next(p) = f(x(p), u(p)), wrapped where periodic and clipped
  /// to the state box. x_next is resized to x's shape and may alias x. Thread-safe (const, no state).
  /// Throws std::invalid_argument when the column counts do not match the grids or the row counts differ.
  virtual void step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const = 0;
  /// r(p) = -(c_p + rho c_o + 0.01 c_a + 0.1 c_f) (paper Eq. 10-11); r must have x.rows() entries.
  virtual void reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const = 0;
  /// How far each row is from the skill's goal, as the reward and the success test measure it: position
  /// error (m, Euclidean) and orientation error (rad: the wrapped angle, or the norm of the wrapped
  /// angles), 0 for a part the skill does not have; both vectors have x.rows() entries.
  virtual void goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m,
                           Eigen::Ref<Eigen::VectorXd> orientation_rad) const = 0;
  /// ok(p) = position error < success_position (0.03 m) and orientation error < success_orientation
  /// (15 degrees), from goal_errors; ok must have x.rows() entries.
  virtual void success(const tt::PointBatch& x, Eigen::Ref<BoolArray> ok) const;

  /// Time step in s.
  double dt() const { return dt_; }
  /// Discount factor per step.
  double gamma() const { return gamma_; }

  /// Every physical constant and grid setting, each with its unit and source; make_skill(name(),
  /// parameters()) rebuilds an identical skill.
  virtual nlohmann::json parameters() const { return params_.to_json(); }

 protected:
  /// Registers the settings every skill has (dt, gamma, the Eq. 10-11 weights and normalisers, the
  /// success thresholds) with their defaults; rho is 0.5 for pushing and 1 otherwise (paper).
  Skill(std::string name, double dt_s, std::string dt_source, double rho);
  /// Called by a derived constructor after it has applied overrides: caches grids and common settings.
  void finish();
  /// c_p = ||position error|| / l_p and c_o = ||orientation error|| / l_o combined as c_p + rho c_o,
  /// plus the action term w_a ||u||: the part of Eq. 10 shared by all skills (negated by the caller).
  double cost(double pos_err_m, double ori_err_rad, double action_norm) const {
    return pos_err_m / l_p_ + rho_ * ori_err_rad / l_o_ + w_a_ * action_norm;
  }
  void check_batch(const tt::PointBatch& x, const tt::PointBatch& u) const;
  void check_rows(const tt::PointBatch& x, Eigen::Index n, const char* what) const;
  /// Throws std::invalid_argument unless both error vectors have x.rows() entries.
  void check_error_sizes(const tt::PointBatch& x, const Eigen::Ref<Eigen::VectorXd>& position_m,
                         const Eigen::Ref<Eigen::VectorXd>& orientation_rad) const;

  ParamSet params_;

 private:
  std::string name_;
  tt::Grid state_grid_;
  tt::Grid action_grid_;
  double dt_ = 0.0;
  double gamma_ = 0.99;
  double rho_ = 1.0;
  double l_p_ = 0.5;
  double l_o_ = kPi;
  double w_a_ = 0.01;
  double success_pos_ = 0.03;
  double success_ori_ = 15.0 * kPi / 180.0;
};

/// Builds a skill by name (push, pivot, pull, pick, place) with optional overrides in the format of
/// Skill::parameters() (any subset; a bare number for a setting, {"nodes": n} etc. for an axis).
/// Throws std::invalid_argument naming an unknown skill and the allowed names, or the bad field, its
/// value and the allowed range.
std::unique_ptr<Skill> make_skill(const std::string& name, const nlohmann::json& overrides = {});

/// The names make_skill accepts, in library order.
std::vector<std::string> skill_names();

}  // namespace lsp::skills
