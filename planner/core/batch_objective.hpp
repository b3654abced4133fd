#pragma once
// BatchObjective: a function to maximise over mixed continuous / categorical variables, evaluated on a
// whole population at once. The skeleton subgoal program is one; tests use known test functions.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/tt/grid.hpp"

namespace lsp::planner {

/// One decision variable.
struct Variable {
  /// A readable name, e.g. "0:push_wall.yaw" (step:operator.variable) for a skeleton.
  std::string name;
  bool categorical = false;
  /// Continuous: bounds (lo <= hi; lo == hi means fixed).
  double lo = 0.0, hi = 0.0;
  /// Categorical: the values a sample may take (z holds the value itself, not its index).
  std::vector<double> values;
};

class BatchObjective {
 public:
  virtual ~BatchObjective() = default;
  virtual const std::vector<Variable>& variables() const = 0;
  /// J(p) = objective of row p of z (N x variables().size()); larger is better.
  virtual void evaluate(const tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) = 0;
  int num_variables() const { return static_cast<int>(variables().size()); }
};

/// A BatchObjective from a callable (tests, benchmarks on test functions).
class FunctionObjective final : public BatchObjective {
 public:
  using Function = std::function<void(const tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J)>;
  FunctionObjective(std::vector<Variable> vars, Function f) : vars_(std::move(vars)), f_(std::move(f)) {}
  const std::vector<Variable>& variables() const override { return vars_; }
  void evaluate(const tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) override { f_(z, J); }

 private:
  std::vector<Variable> vars_;
  Function f_;
};

}  // namespace lsp::planner
