#include "trainer/rl/continuous_actions.hpp"

#include <stdexcept>
#include <string>

namespace lsp::trainer {

ContinuousActions::ContinuousActions(const skills::Skill& skill) {
  const tt::Grid& sg = skill.state_grid();
  const tt::Grid& ag = skill.action_grid();
  full_dims_ = ag.dims();
  state_dims_ = sg.dims();
  std::vector<double> lo, hi;
  for (int k = 0; k < ag.dims(); ++k) {
    const tt::Axis& a = ag.axis(k);
    if (!a.is_categorical()) {
      columns_.push_back(k);
      lo.push_back(a.lo());
      hi.push_back(a.hi());
      continue;
    }
    Fixed f;
    f.column = k;
    f.value = a.node(0);
    for (int s = 0; s < sg.dims(); ++s)
      if (sg.axis(s).is_categorical() && sg.axis(s).nodes() == a.nodes()) {
        f.state_col = s;
        break;
      }
    fixed_.push_back(f);
  }
  if (columns_.empty())
    throw std::invalid_argument("ContinuousActions: skill '" + skill.name() + "' has no continuous action dimension");
  lo_ = Eigen::Map<const Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  hi_ = Eigen::Map<const Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

void ContinuousActions::expand(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& full) const {
  if (x.cols() != state_dims_ || u.cols() != dims() || x.rows() != u.rows())
    throw std::invalid_argument("ContinuousActions::expand: got states " + std::to_string(x.rows()) + " x " + std::to_string(x.cols()) +
                                " and actions " + std::to_string(u.rows()) + " x " + std::to_string(u.cols()) + ", expected N x " +
                                std::to_string(state_dims_) + " and N x " + std::to_string(dims()));
  if (full.rows() != x.rows() || full.cols() != full_dims_) full.resize(x.rows(), full_dims_);
  for (int j = 0; j < dims(); ++j) full.col(columns_[j]) = u.col(j);
  for (const Fixed& f : fixed_) {
    if (f.state_col >= 0)
      full.col(f.column) = x.col(f.state_col);
    else
      full.col(f.column).setConstant(f.value);
  }
}

}  // namespace lsp::trainer
