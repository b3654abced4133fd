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
