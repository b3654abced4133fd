#include "common/tt/grid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lsp::tt {

Axis Axis::continuous(std::string name, double lo, double hi, int n) {
  if (n < 2) {
    throw std::invalid_argument("axis '" + name + "': n = " + std::to_string(n) + " nodes, need n >= 2");
  }
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    std::ostringstream msg;
    msg << "axis '" << name << "': bounds [" << lo << ", " << hi << "] must be finite with lo < hi";
    throw std::invalid_argument(msg.str());
  }
  Axis a;
  a.name_ = std::move(name);
  a.kind_ = AxisKind::continuous;
  a.nodes_.resize(n);
  // Nodes computed from the ends (not by accumulation) so the last node is exactly hi.
  for (int i = 0; i < n; ++i) a.nodes_[i] = lo + (hi - lo) * (static_cast<double>(i) / (n - 1));
  a.nodes_.back() = hi;
  return a;
}

Axis Axis::continuous_nodes(std::string name, std::vector<double> nodes) {
  const int n = static_cast<int>(nodes.size());
  if (n < 2) throw std::invalid_argument("axis '" + name + "': " + std::to_string(n) + " nodes, need n >= 2");
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(nodes[i])) throw std::invalid_argument("axis '" + name + "': node " + std::to_string(i) + " is not finite");
    if (i > 0 && !(nodes[i] > nodes[i - 1]))
      throw std::invalid_argument("axis '" + name + "': nodes are not strictly increasing at index " + std::to_string(i));
  }
  Axis a = continuous(std::move(name), nodes.front(), nodes.back(), n);
  if (a.nodes_ != nodes) {
    a.nodes_ = std::move(nodes);
    a.uniform_ = false;
  }
  return a;
}

Axis Axis::graded(std::string name, double lo, double hi, int n, double g) {
  if (!(g >= 0.0 && g <= 20.0))
    throw std::invalid_argument("axis '" + name + "': grading g = " + std::to_string(g) + " is out of range; allowed [0, 20]");
  Axis a = continuous(std::move(name), lo, hi, n);
  if (g == 0.0) return a;
  const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo), sg = std::sinh(g);
  std::vector<double> nodes(n);
  for (int i = 0; i < n; ++i) {
    const double t = -1.0 + 2.0 * static_cast<double>(i) / (n - 1);
    nodes[i] = mid + half * std::sinh(g * t) / sg;
  }
  nodes.front() = lo;  // exact ends, as continuous()
  nodes.back() = hi;
  if (n % 2 == 1) nodes[n / 2] = mid;  // the middle (the goal of a regulating skill) is a node
  return continuous_nodes(a.name(), std::move(nodes));
}

Axis Axis::categorical(std::string name, std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("axis '" + name + "': a categorical axis needs at least one value");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) throw std::invalid_argument("axis '" + name + "': categorical value is not finite");
    for (std::size_t j = 0; j < i; ++j)
      if (values[j] == values[i]) throw std::invalid_argument("axis '" + name + "': categorical values must be distinct");
  }
  Axis a;
  a.name_ = std::move(name);
  a.kind_ = AxisKind::categorical;
  a.nodes_ = std::move(values);
  return a;
}

int Axis::nearest(double x) const {
  if (kind_ == AxisKind::continuous && !uniform_) {
    const Bracket b = bracket(x);
    return (b.w > 0.5) ? b.lo + 1 : b.lo;
  }
  if (kind_ == AxisKind::continuous) {
    const int n = size();
    const double t = (x - lo()) / (hi() - lo()) * (n - 1);
    if (!(t > 0)) return 0;  // also catches NaN
    if (t >= n - 1) return n - 1;
    return static_cast<int>(std::lround(t));
  }
  int best = 0;
  for (int i = 1; i < size(); ++i)
    if (std::abs(nodes_[i] - x) < std::abs(nodes_[best] - x)) best = i;
  return best;
}

Bracket Axis::bracket(double x) const {
  if (kind_ == AxisKind::categorical) return {nearest(x), 0.0};
  const int n = size();
  if (!uniform_) {
    if (!(x > nodes_.front())) return {0, 0.0};  // also catches NaN
    if (x >= nodes_.back()) return {n - 1, 0.0};
    const int i = std::min(static_cast<int>(std::upper_bound(nodes_.begin(), nodes_.end(), x) - nodes_.begin()) - 1, n - 2);
    return {i, (x - nodes_[i]) / (nodes_[i + 1] - nodes_[i])};
  }
  const double t = (x - lo()) / (hi() - lo()) * (n - 1);
  if (!(t > 0)) return {0, 0.0};
  if (t >= n - 1) return {n - 1, 0.0};
  const int i = std::min(static_cast<int>(t), n - 2);
  return {i, t - i};
}

std::vector<int> Grid::sizes() const {
  std::vector<int> s(axes_.size());
  for (std::size_t k = 0; k < axes_.size(); ++k) s[k] = axes_[k].size();
  return s;
}

PointBatch Grid::values(const IndexBatch& idx) const {
  if (idx.cols() != dims()) throw std::invalid_argument("Grid::values: index batch has " + std::to_string(idx.cols()) + " columns, grid has " + std::to_string(dims()) + " dimensions");
  PointBatch x(idx.rows(), idx.cols());
  for (Eigen::Index p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < dims(); ++k) x(p, k) = axes_[k].node(idx(p, k));
  return x;
}

IndexBatch Grid::nearest(const PointBatch& x) const {
  if (x.cols() != dims()) throw std::invalid_argument("Grid::nearest: point batch has " + std::to_string(x.cols()) + " columns, grid has " + std::to_string(dims()) + " dimensions");
  IndexBatch idx(x.rows(), x.cols());
  for (Eigen::Index p = 0; p < x.rows(); ++p)
    for (int k = 0; k < dims(); ++k) idx(p, k) = axes_[k].nearest(x(p, k));
  return idx;
}

Grid Grid::slice(int first, int count) const {
  if (first < 0 || count < 0 || first + count > dims()) throw std::out_of_range("Grid::slice: range out of bounds");
  return Grid(std::vector<Axis>(axes_.begin() + first, axes_.begin() + first + count));
}

Grid Grid::concat(const Grid& other) const {
  std::vector<Axis> a = axes_;
  a.insert(a.end(), other.axes_.begin(), other.axes_.end());
  return Grid(std::move(a));
}

}  // namespace lsp::tt
