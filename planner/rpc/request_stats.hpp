#pragma once
// Counters behind the `status` method: requests, errors, per-method counts and latency percentiles
// over a sliding window of the most recent requests. Thread-safe.

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// Nearest-rank percentile of `values` (p in [0, 100]): the smallest value with at least p % of the
/// values <= it. 0 for an empty set. Takes a copy because it partially sorts.
double percentile_nearest_rank(std::vector<double> values, double p);

class RequestStats {
 public:
  /// window: how many of the most recent latencies the percentiles are taken over (>= 1).
  explicit RequestStats(std::size_t window = 1024);

  /// One request finished: error_code 0 for a result, else its JSON-RPC error code. `method` is empty
  /// when the request never named a registered method (parse errors, invalid requests, unknown
  /// methods) so that clients cannot grow the per-method map.
  void record(const std::string& method, int error_code, double latency_ms);

  std::uint64_t requests() const;
  std::uint64_t errors() const;

  /// {"requests", "errors", "error_codes": {code: count}, "methods": {name: count}, "latency_ms":
  /// {"p50", "p90", "p99", "window"}}.
  nlohmann::json to_json() const;

 private:
  mutable std::mutex mutex_;
  std::uint64_t requests_ = 0;
  std::uint64_t errors_ = 0;
  std::map<std::string, std::uint64_t> per_method_;
  std::map<int, std::uint64_t> per_code_;
  std::vector<double> window_;  // ring buffer of latencies in ms
  std::size_t next_ = 0;
  std::size_t capacity_;
};

}  // namespace lsp::planner
