#pragma once
// SkeletonObjective: the subgoal program of one skill skeleton (paper Eq. 8 with Psi of Eq. 15),
//   J(z) = sum_k V_k(Gamma_k(x̄_k0, x̄_kT)) - lambda ||x̄_KT - x̄_T||_scored - w (switch-constraint and
//          out-of-model violations),
// where z are the decision variables the skeleton's operators free. A population is evaluated as one
// batch per skill segment through TensorTrain::eval (no per-sample TT calls).

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/store/model_store.hpp"
#include "common/tt/grid.hpp"
#include "planner/core/batch_objective.hpp"
#include "planner/core/folded_tt.hpp"
#include "planner/core/geometry.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {

/// Skill name -> the stored model (the planner uses its "value" tensor; verification its "advantage").
using SkillLibrary = std::map<std::string, store::Model>;

/// The scored part of the target configuration.
struct Target {
  /// A full configuration (dims() entries); only the `scored` coordinates matter.
  Eigen::VectorXd value;
  /// Coordinates (Coord) that enter the final error, ascending.
  std::vector<int> scored;
};

struct ObjectiveConfig {
  /// What the path term scores. value: sum_k V_k (LSP, Eq. 8). euclidean: -sum_k ||x̄_kT - x̄_k0||
  /// (configuration distance, angles wrapped), the STAP-style feasibility search that prefers the
  /// feasible subgoal closest to where each step starts; details() still reports the true V_k.
  enum class PathCost { value, euclidean };
  PathCost path_cost = PathCost::value;
  /// lambda of Psi (paper Eq. 15), per unit of final error; >= 0.
  double lambda = 100.0;
  /// Weight of switch-constraint and out-of-model violations (m or rad), per unit; >= 0. An exact
  /// penalty: a metre of violation may buy up to a metre of final error (lambda) plus what the values
  /// gain on the way (their slope, in reward units per metre), so it must cost more than both; ten
  /// times the default lambda. Equal weights would leave the optimum on the violating side whenever
  /// the values favour it.
  double violation_weight = 1000.0;
};

/// Everything about one decision vector: the subgoals x̄_kT (one configuration per step), V_k per step
/// (a pick sums its approach and carry segments), J, final error and the total violation.
struct Evaluation {
  std::vector<Eigen::VectorXd> subgoals;
  std::vector<double> values;
  /// Per step, the skill state of each segment (Gamma_k(x̄_k0, x̄_kT); a pick has approach and carry)
  /// and the skill it runs: where verification starts the policy rollouts.
  std::vector<std::vector<Eigen::VectorXd>> segment_states;
  std::vector<std::string> skills;
  double objective = 0.0;
  double final_error = 0.0;
  double violation = 0.0;
  /// Per step, the part of `violation` its switch constraints contribute (the rest is skill states
  /// outside their trained boxes: segment_states against the skills' grids).
  std::vector<double> step_violations;
};

/// What the structural screen found (SkeletonObjective::structural_bound): the bound, and for the
/// categorical choice that attains it the scored coordinates no continuous variable moves, with their
/// final value and the target's.
struct StructuralBound {
  struct Fixed {
    int coord = 0;
    double value = 0.0;
    double target = 0.0;
  };
  double bound = 0.0;
  std::vector<Fixed> fixed;
  /// Per step, per segment of the step (Evaluation::segment_states' shape), per skill-state column:
  /// true when no probe of any categorical choice moved it (set by the skeleton, e.g. a pivot's start
  /// and goal angles). Empty when the screen did not run.
  std::vector<std::vector<std::vector<bool>>> fixed_states;
};

/// Preallocated buffers of one batched evaluation; reuse it across calls of the same batch size.
struct ObjectiveWorkspace {
  /// Skill states per segment, N x skill dims.
  std::vector<tt::PointBatch> states;
  Eigen::VectorXd violation;
  Eigen::VectorXd error;
  Eigen::VectorXd distance;
  /// Per segment: its value TT with the population's constant columns contracted (kept across calls).
  std::vector<FoldedTt> folded;
  int rows = 0;
};

class SkeletonObjective final : public BatchObjective {
 public:
  /// actions: lifted PDDL action names of the skeleton, in order; x0: initial configuration (dims()
  /// entries); every skill the actions run must be in `library` with a "value" tensor whose grid has
  /// the skill's state dimensions. Throws std::invalid_argument naming the operator, skill or size.
  SkeletonObjective(const DomainGeometry& geometry, const SkillLibrary& library, std::vector<std::string> actions,
                    Eigen::VectorXd x0, Target target, ObjectiveConfig config = {});

  const std::vector<Variable>& variables() const override { return vars_; }
  /// BatchObjective: evaluate with the object's own workspace (not thread-safe on one object).
  void evaluate(const tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) override { evaluate(z, own_, J); }
  const std::vector<std::string>& actions() const { return actions_; }
  int steps() const { return static_cast<int>(actions_.size()); }
  const ObjectiveConfig& config() const { return config_; }

  /// J for each row of z (N x num_variables(), categorical columns hold one of their values);
  /// error(p) and violation(p) are left in ws. Thread-safe for distinct workspaces.
  void evaluate(const tt::PointBatch& z, ObjectiveWorkspace& ws, Eigen::Ref<Eigen::VectorXd> J) const;
  /// Full details of one decision vector.
  Evaluation details(const Eigen::VectorXd& z) const;

  /// Final configurations x̄_KT for each row of z (kinematics only, no values): out is N x dims; with
  /// `states`, also every segment's skill state (one N x skill dims batch per segment).
  void final_configurations(const tt::PointBatch& z, tt::PointBatch& out, std::vector<tt::PointBatch>* states = nullptr) const;
  /// A structural lower bound on the final error: for every combination of the categorical values,
  /// the scored coordinates whose final value does not move when the continuous variables are probed
  /// at `probes` random points (their dependence on them is structurally nil: set by rules or
  /// untouched) give an error no continuous choice can reduce; the bound is the smallest such error
  /// over the combinations. Returns 0 (no screen) when there are more than max_combinations.
  /// The MCTS uses it to skip optimising skeletons that cannot reach the target.
  double error_lower_bound(int probes = 8, std::uint64_t seed = 0, int max_combinations = 256) const {
    return structural_bound(probes, seed, max_combinations).bound;
  }
  /// error_lower_bound with the coordinates behind it.
  StructuralBound structural_bound(int probes = 8, std::uint64_t seed = 0, int max_combinations = 256) const;

 private:
  struct Segment {
    std::string skill;
    const store::NamedTT* value = nullptr;
    int dims = 0;
  };
  // Moves row x (dims()) through step k with decision row z (the step's operator model); writes the
  // step's skill states into states[seg] (row p) and adds the constraint violation to *violation.
  void apply_step(int k, const double* z, double* x, std::vector<tt::PointBatch>& states, Eigen::Index p, double* violation) const;
  double final_error(const double* x) const;
  double box_violation(int seg, const tt::PointBatch& s, Eigen::Index p) const;
  void prepare(ObjectiveWorkspace& ws, int rows) const;

  ObjectiveWorkspace own_;
  const DomainGeometry* geo_;
  std::vector<std::string> actions_;
  Eigen::VectorXd x0_;
  Target target_;
  ObjectiveConfig config_;
  std::vector<Variable> vars_;
  std::vector<StepBinding> steps_;
  std::vector<Segment> segments_;
  // Per segment: the trained box (contact columns set from the end effector are clamped into it).
  std::vector<SegmentBox> boxes_;
  // Per segment: the continuous axes (the ones the box violation checks).
  std::vector<std::vector<int>> seg_continuous_;
};

/// Wrapped difference a - b in (-pi, pi].
double angle_diff(double a, double b);
/// Euclidean distance of two configurations (dims entries each), angle differences wrapped.
double configuration_distance(const double* a, const double* b, int dims);

}  // namespace lsp::planner
