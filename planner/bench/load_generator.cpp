#include "planner/bench/load_generator.hpp"

#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "common/base/text.hpp"
#include "planner/rpc/request_stats.hpp"
#include "planner/rpc/rpc_client.hpp"

namespace lsp::planner {

namespace {

void check_range(const char* name, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    throw std::invalid_argument(outside_message(name, static_cast<double>(v), static_cast<double>(lo), static_cast<double>(hi)));
}

}  // namespace

nlohmann::json LoadReport::to_json() const {
  return {{"clients", clients},         {"requests", requests},   {"failed", failed},
          {"elapsed_s", elapsed_s},     {"throughput_per_s", throughput_per_s},
          {"latency_ms", {{"p50", p50_ms}, {"p90", p90_ms}, {"p99", p99_ms}}},
          {"first_errors", first_errors}};
}

LoadReport run_load(const std::string& socket_path, const LoadConfig& config, const RequestMaker& make,
                    const ResultCheck& check) {
  check_range("clients", config.clients, 1, 1024);
  check_range("requests_per_client", config.requests_per_client, 1, 10'000'000);
  check_range("timeout_ms", config.timeout_ms, 1, 3'600'000);
  if (!make) throw std::invalid_argument("run_load: empty RequestMaker");

  using Clock = std::chrono::steady_clock;
  const auto n = static_cast<std::size_t>(config.requests_per_client);
  std::vector<std::vector<double>> latencies(static_cast<std::size_t>(config.clients));
  std::vector<std::int64_t> failures(static_cast<std::size_t>(config.clients), 0);
  std::mutex errors_mutex;
  LoadReport report;
  const auto note = [&](const std::string& message) {
    std::lock_guard<std::mutex> lock(errors_mutex);
    if (report.first_errors.size() < 5) report.first_errors.push_back(message);
  };

  const auto client_body = [&](int c) {
    auto& mine = latencies[static_cast<std::size_t>(c)];
    mine.reserve(n);  // no allocation while timing
    std::mt19937_64 rng(config.seed + static_cast<std::uint64_t>(c));
    try {
      RpcClient client(socket_path, config.timeout_ms);
      for (int i = 0; i < config.requests_per_client; ++i) {
        auto [method, params] = make(c, i, rng);
        const auto t0 = Clock::now();
        const nlohmann::json response = client.call(method, params);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (response.contains("error")) {
          ++failures[static_cast<std::size_t>(c)];
          note(method + ": " + response["error"].dump());
        } else if (check && !check(method, response.value("result", nlohmann::json()))) {
          ++failures[static_cast<std::size_t>(c)];
          note(method + ": result failed the check");
        } else {
          mine.push_back(ms);
        }
      }
    } catch (const std::exception& e) {
      // Whatever was not answered counts as failed.
      failures[static_cast<std::size_t>(c)] = config.requests_per_client - static_cast<std::int64_t>(mine.size());
      note(std::string("client ") + std::to_string(c) + ": " + e.what());
    }
  };

  const auto start = Clock::now();
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(config.clients));
  for (int c = 0; c < config.clients; ++c) threads.emplace_back(client_body, c);
  for (auto& t : threads) t.join();
  report.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();

  std::vector<double> all;
  for (const auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  report.clients = config.clients;
  report.requests = static_cast<std::int64_t>(config.clients) * config.requests_per_client;
  for (const auto f : failures) report.failed += f;
  report.throughput_per_s = report.elapsed_s > 0 ? static_cast<double>(all.size()) / report.elapsed_s : 0.0;
  report.p50_ms = percentile_nearest_rank(all, 50);
  report.p90_ms = percentile_nearest_rank(all, 90);
  report.p99_ms = percentile_nearest_rank(all, 99);
  return report;
}

}  // namespace lsp::planner
