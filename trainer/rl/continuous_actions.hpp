#pragma once
// ContinuousActions: the continuous part of a skill's action space, for learners that cannot handle
// hybrid actions (SAC, PPO). The categorical action columns are held fixed: one whose values equal a
// categorical state axis's copies that state column (push: f_n = f_c, keep the current face, as the
// paper did for fairness), any other takes its first value.

#include <vector>

#include <Eigen/Core>

#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"

namespace lsp::trainer {

class ContinuousActions {
 public:
  ContinuousActions() = default;
  /// Throws std::invalid_argument when the skill has no continuous action dimension.
  explicit ContinuousActions(const skills::Skill& skill);

  /// Continuous action dimensions exposed to the learner.
  int dims() const { return static_cast<int>(columns_.size()); }
  /// Width of the skill's full action.
  int full_dims() const { return full_dims_; }
  /// Skill action column of continuous dimension j.
  int column(int j) const { return columns_[j]; }
  /// Box of the continuous dimensions, skill units.
  const Eigen::VectorXd& lo() const { return lo_; }
  const Eigen::VectorXd& hi() const { return hi_; }

  /// full.row(p): the skill action with continuous columns from u.row(p) and categorical columns fixed
  /// as described above (copied from x.row(p) where they follow the state). full is resized to
  /// (x.rows(), full_dims()). Throws std::invalid_argument on mismatched batch shapes.
  void expand(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& full) const;

 private:
  int full_dims_ = 0;
  int state_dims_ = 0;
  std::vector<int> columns_;
  Eigen::VectorXd lo_, hi_;
  struct Fixed {
    int column = 0;       ///< skill action column
    int state_col = -1;   ///< state column copied, or -1 for the constant
    double value = 0.0;   ///< constant when state_col < 0
  };
  std::vector<Fixed> fixed_;
};

}  // namespace lsp::trainer
