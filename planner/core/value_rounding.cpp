#include "planner/core/value_rounding.hpp"

#include <random>
#include <stdexcept>

#include "common/base/text.hpp"

namespace lsp::planner {

ValueRounding round_value(store::Model& model, double rel_tol, int probes, std::uint64_t seed) {
  if (!(rel_tol >= 0.0 && rel_tol < 1.0)) throw std::invalid_argument(outside_message("value rounding", rel_tol, 0.0, 1.0, false, true));
  model.tensor("value");  // throws StoreError naming the skill when it has none
  store::NamedTT& v = model.tensors.at("value");
  ValueRounding r;
  r.rel_tol = rel_tol;
  r.ranks_before = v.tt.ranks();
  r.ranks_after = r.ranks_before;
  if (rel_tol == 0.0) return r;
  const int d = v.grid.dims();
  tt::PointBatch x(probes, d);
  std::mt19937_64 rng(seed);
  for (int a = 0; a < d; ++a) {
    const tt::Axis& axis = v.grid.axis(a);
    std::uniform_real_distribution<double> u(axis.lo(), axis.hi());
    for (int p = 0; p < probes; ++p) x(p, a) = axis.is_categorical() ? axis.node(static_cast<int>(rng() % axis.size())) : u(rng);
  }
  const Eigen::VectorXd before = v.tt.eval(v.grid, x);
  v.tt.round(rel_tol);
  r.ranks_after = v.tt.ranks();
  r.probes = probes;
  r.range = before.maxCoeff() - before.minCoeff();
  const double err = (v.tt.eval(v.grid, x) - before).cwiseAbs().maxCoeff();
  r.max_error_fraction = r.range > 0.0 ? err / r.range : err;
  return r;
}

nlohmann::json to_json(const ValueRounding& r) {
  return {{"rel_tol", r.rel_tol}, {"ranks_before", r.ranks_before}, {"ranks_after", r.ranks_after},
          {"max_error_fraction", r.max_error_fraction}, {"range", r.range}, {"probes", r.probes}};
}

}  // namespace lsp::planner
