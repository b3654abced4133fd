#include "planner/rpc/request_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lsp::planner {

double percentile_nearest_rank(std::vector<double> values, double p) {
  if (!(p >= 0.0 && p <= 100.0))
    throw std::invalid_argument("percentile_nearest_rank: p = " + std::to_string(p) + " is outside [0, 100]");
  if (values.empty()) return 0.0;
  const auto n = values.size();
  // rank = ceil(p/100 * n), 1-based, at least 1.
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
  rank = std::clamp<std::size_t>(rank, 1, n);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank - 1), values.end());
  return values[rank - 1];
}

RequestStats::RequestStats(std::size_t window) : capacity_(window) {
  if (window == 0) throw std::invalid_argument("RequestStats: window must be >= 1, got 0");
  window_.reserve(window);
}

void RequestStats::record(const std::string& method, int error_code, double latency_ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_;
  if (error_code != 0) ++errors_, ++per_code_[error_code];
  if (!method.empty()) ++per_method_[method];
  if (window_.size() < capacity_) {
    window_.push_back(latency_ms);
  } else {
    window_[next_] = latency_ms;
    next_ = (next_ + 1) % capacity_;
  }
}

std::uint64_t RequestStats::requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

std::uint64_t RequestStats::errors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return errors_;
}

nlohmann::json RequestStats::to_json() const {
  std::vector<double> latencies;
  nlohmann::json j;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latencies = window_;
    j["requests"] = requests_;
    j["errors"] = errors_;
    j["methods"] = nlohmann::json::object();
    for (const auto& [name, count] : per_method_) j["methods"][name] = count;
    j["error_codes"] = nlohmann::json::object();
    for (const auto& [code, count] : per_code_) j["error_codes"][std::to_string(code)] = count;
  }
  j["latency_ms"] = {{"p50", percentile_nearest_rank(latencies, 50)},
                     {"p90", percentile_nearest_rank(latencies, 90)},
                     {"p99", percentile_nearest_rank(latencies, 99)},
                     {"window", latencies.size()}};
  return j;
}

}  // namespace lsp::planner
