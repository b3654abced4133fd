#pragma once
// A Grid discretises a box: per dimension either continuous [lo, hi] with n nodes (uniform, or graded:
// any strictly increasing nodes) or a finite categorical set of values. It maps node indices to values and continuous points to the
// neighbouring nodes used for interpolation.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace lsp::tt {

/// Row-major batch of N points in d dimensions: row p is one point (contiguous in memory).
using PointBatch = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Row-major batch of N multi-indices in d dimensions.
using IndexBatch = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

enum class AxisKind { continuous, categorical };

/// Where a coordinate falls between two neighbouring nodes: value = (1 - w) node[lo] + w node[lo + 1].
/// For categorical axes and clamped ends w = 0 (only node lo is used).
struct Bracket {
  int lo = 0;
  double w = 0.0;
};

/// One dimension of a grid.
class Axis {
 public:
  /// n uniform nodes on [lo, hi]; throws std::invalid_argument unless n >= 2, lo < hi, both finite.
  static Axis continuous(std::string name, double lo, double hi, int n);
  /// A continuous axis over the given nodes (at least 2, finite, strictly increasing): a graded axis.
  /// Nodes that are uniform to the last bit give the same axis as continuous().
  static Axis continuous_nodes(std::string name, std::vector<double> nodes);
  /// n nodes on [lo, hi] graded towards the middle: mid + half sinh(g t) / sinh(g), t uniform in
  /// [-1, 1]; the spacing at the middle is g / sinh(g) times the uniform one. g = 0: continuous().
  /// Throws std::invalid_argument like continuous(), or unless 0 <= g <= 20.
  static Axis graded(std::string name, double lo, double hi, int n, double g);
  /// A categorical axis over the given distinct values (at least one), kept in the given order.
  static Axis categorical(std::string name, std::vector<double> values);

  const std::string& name() const { return name_; }
  AxisKind kind() const { return kind_; }
  bool is_categorical() const { return kind_ == AxisKind::categorical; }
  /// Continuous with equally spaced nodes (bracket() is then a division, otherwise a binary search).
  bool is_uniform() const { return uniform_; }
  int size() const { return static_cast<int>(nodes_.size()); }
  double lo() const { return nodes_.front(); }
  double hi() const { return nodes_.back(); }
  double node(int i) const { return nodes_[i]; }
  const std::vector<double>& nodes() const { return nodes_; }

  /// Continuous: neighbouring nodes of x (clamped to [lo, hi]). Categorical: the nearest value, w = 0.
  Bracket bracket(double x) const;
  /// Index of the node nearest to x (clamped).
  int nearest(double x) const;

  bool operator==(const Axis& o) const { return name_ == o.name_ && kind_ == o.kind_ && nodes_ == o.nodes_; }

 private:
  std::string name_;
  AxisKind kind_ = AxisKind::continuous;
  std::vector<double> nodes_;
  bool uniform_ = true;
};

/// A product grid: one Axis per dimension.
class Grid {
 public:
  Grid() = default;
  explicit Grid(std::vector<Axis> axes) : axes_(std::move(axes)) {}

  int dims() const { return static_cast<int>(axes_.size()); }
  const Axis& axis(int k) const { return axes_[k]; }
  const std::vector<Axis>& axes() const { return axes_; }
  std::vector<int> sizes() const;

  /// Values of the nodes at the given multi-indices (N x d).
  PointBatch values(const IndexBatch& idx) const;
  /// Nearest node of each point (N x d), clamped to the box.
  IndexBatch nearest(const PointBatch& x) const;
  /// Grid restricted to dimensions [first, first + count).
  Grid slice(int first, int count) const;
  /// Concatenation of two grids (this grid's dimensions first).
  Grid concat(const Grid& other) const;

  bool operator==(const Grid& o) const { return axes_ == o.axes_; }

 private:
  std::vector<Axis> axes_;
};

}  // namespace lsp::tt
