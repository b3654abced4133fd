#pragma once
// Drives a daemon with N concurrent clients, each on its own connection sending requests back to back,
// and reports throughput, latency percentiles and failures — the core of `lsp-plan-bench daemon`.

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace lsp::planner {

struct LoadConfig {
  /// Concurrent clients (one connection and one thread each); [1, 1024].
  int clients = 16;
  /// Requests each client sends, one after the other; [1, 10000000].
  int requests_per_client = 100;
  /// Limit on each reply wait, in ms; a timeout counts as a failure; [1, 3600000].
  int timeout_ms = 30000;
  /// Seed of the per-client generators handed to the RequestMaker (client c uses seed + c).
  std::uint64_t seed = 1;
};

/// Method and params of request `index` of `client`. Called from the client threads concurrently: it
/// must be thread-safe; `rng` is that client's own generator.
using RequestMaker =
    std::function<std::pair<std::string, nlohmann::json>(int client, int index, std::mt19937_64& rng)>;
/// Whether a result is correct; a false counts as a failure. Called concurrently.
using ResultCheck = std::function<bool(const std::string& method, const nlohmann::json& result)>;

struct LoadReport {
  int clients = 0;
  std::int64_t requests = 0;  ///< sent
  std::int64_t failed = 0;    ///< error replies, failed checks, timeouts, broken connections
  double elapsed_s = 0.0;
  double throughput_per_s = 0.0;  ///< successful replies per second of wall time
  double p50_ms = 0.0, p90_ms = 0.0, p99_ms = 0.0;  ///< client-side round trip, successful requests
  std::vector<std::string> first_errors;  ///< up to 5 failure messages, for diagnosis

  nlohmann::json to_json() const;
};

/// Runs the load; throws std::invalid_argument naming a config field out of range. A client that
/// cannot connect counts all its requests as failed.
LoadReport run_load(const std::string& socket_path, const LoadConfig& config, const RequestMaker& make,
                    const ResultCheck& check = {});

}  // namespace lsp::planner
