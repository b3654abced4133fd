#include "planner/daemon/plan_client.hpp"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <sstream>
#include <thread>

#include "planner/daemon/load_generator.hpp"
#include "planner/daemon/rpc_client.hpp"

namespace lsp::planner {

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string scalar_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    std::ostringstream s;
    s << std::setprecision(4) << v.get<double>();
    return s.str();
  }
  return v.dump();
}

// Runs a subcommand body, mapping ClientFailure to its message on `err` and its exit code.
template <class Body>
int guarded(std::ostream& err, Body&& body) {
  try {
    return body();
  } catch (const ClientFailure& e) {
    err << "lsp-plan: " << e.what() << "\n";
    return e.code();
  }
}

RpcClient connect(const ClientOptions& options) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(options.connect_wait_ms);
  for (;;) {
    try {
      return RpcClient(options.socket_path, options.timeout_ms);
    } catch (const ConnectError& e) {
      if (std::chrono::steady_clock::now() >= give_up)
        throw ClientFailure(exit_code::cannot_connect, std::string(e.what()) + " (is lsp-plannerd running?)");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

bool has_error(const nlohmann::json& response) {
  if (response.is_array())
    return std::any_of(response.begin(), response.end(), [](const nlohmann::json& r) { return has_error(r); });
  return response.is_object() && response.contains("error");
}

bool is_notification(const nlohmann::json& request) {
  if (request.is_array())
    return !request.empty() &&
           std::all_of(request.begin(), request.end(), [](const nlohmann::json& r) { return is_notification(r); });
  return request.is_object() && request.contains("method") && !request.contains("id");
}

}  // namespace

nlohmann::json call_daemon(const ClientOptions& options, const std::string& method, const nlohmann::json& params) {
  RpcClient client = connect(options);
  nlohmann::json response;
  try {
    response = client.call(method, params);
  } catch (const TransportError& e) {
    throw ClientFailure(exit_code::no_reply, std::string(method) + ": " + e.what());
  }
  if (response.contains("error")) {
    const auto& e = response["error"];
    throw ClientFailure(exit_code::server_error, method + ": error " + e.value("code", nlohmann::json(0)).dump() +
                                                     ": " + e.value("message", std::string("(no message)")));
  }
  return response.value("result", nlohmann::json());
}

void print_table(std::ostream& out, const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows) {
  std::size_t columns = header.size();
  for (const auto& row : rows) columns = std::max(columns, row.size());
  std::vector<std::size_t> width(columns, 0);
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      text += cells[c];
      if (c + 1 < cells.size()) text += std::string(width[c] - cells[c].size() + 2, ' ');
    }
    out << text << "\n";
  };
  if (!header.empty()) line(header);
  for (const auto& row : rows) line(row);
}

int run_status(const ClientOptions& options, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json r = call_daemon(options, "status");
    if (options.json) {
      out << r.dump() << "\n";
      return exit_code::ok;
    }
    const auto& lat = r.at("latency_ms");
    std::string methods;
    for (const auto& [name, count] : r.at("methods").items())
      methods += (methods.empty() ? "" : ", ") + name + " " + count.dump();
    std::vector<std::vector<std::string>> rows{
        {"uptime", fixed(r.at("uptime_s").get<double>(), 1) + " s"},
        {"requests", r.at("requests").dump() + " (" + r.at("errors").dump() + " errors)"},
        {"latency", "p50 " + fixed(lat.at("p50").get<double>(), 3) + " ms, p90 " + fixed(lat.at("p90").get<double>(), 3) +
                        " ms, p99 " + fixed(lat.at("p99").get<double>(), 3) + " ms over the last " +
                        lat.at("window").dump() + " requests"},
        {"threads", r.at("threads").dump()},
        {"connections", r.at("connections").dump()},
        {"reloads", r.at("reloads").at("ok").dump() + " ok, " + r.at("reloads").at("failed").dump() + " failed"},
        {"methods", methods.empty() ? "-" : methods},
        {"pid", r.at("pid").dump()}};
    print_table(out, {}, rows);
    return exit_code::ok;
  });
}

int run_skills(const ClientOptions& options, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json r = call_daemon(options, "skills");
    if (options.json) {
      out << r.dump() << "\n";
      return exit_code::ok;
    }
    std::vector<std::vector<std::string>> rows;
    for (const auto& s : r.at("skills")) {
      std::string tensors;
      const nlohmann::json tensor_info = s.value("tensors", nlohmann::json::object());
      for (const auto& [name, t] : tensor_info.items())
        tensors += (tensors.empty() ? "" : ", ") + name + " " + t.value("dims", nlohmann::json(0)).dump() + "-D rank<=" +
                   t.value("max_rank", nlohmann::json(0)).dump();
      std::string metrics;
      const auto meta = s.value("metadata", nlohmann::json::object());
      if (meta.contains("metrics") && meta["metrics"].is_object())
        for (const auto& [name, v] : meta["metrics"].items())
          if (v.is_primitive()) metrics += (metrics.empty() ? "" : " ") + name + "=" + scalar_text(v);
      rows.push_back({s.value("name", std::string("?")), tensors.empty() ? "-" : tensors, metrics.empty() ? "-" : metrics});
    }
    if (rows.empty()) {
      out << "no skills loaded\n";
    } else {
      print_table(out, {"skill", "tensors", "metrics"}, rows);
    }
    const nlohmann::json skipped = r.value("skipped", nlohmann::json::array());
    for (const auto& s : skipped) out << "skipped: " << scalar_text(s) << "\n";
    return exit_code::ok;
  });
}

int run_domains(const ClientOptions& options, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json r = call_daemon(options, "domains");
    if (options.json) {
      out << r.dump() << "\n";
      return exit_code::ok;
    }
    std::vector<std::vector<std::string>> rows;
    for (const auto& d : r.at("domains")) {
      std::string actions;
      const nlohmann::json action_list = d.value("actions", nlohmann::json::array());
      for (const auto& a : action_list)
        actions += (actions.empty() ? "" : " ") + a.value("name", std::string("?"));
      rows.push_back({d.value("name", std::string("?")), d.value("has_problem", false) ? "yes" : "no",
                      actions.empty() ? "-" : actions});
    }
    if (rows.empty()) {
      out << "no domains loaded\n";
    } else {
      print_table(out, {"domain", "problem", "actions"}, rows);
    }
    return exit_code::ok;
  });
}

int run_reload(const ClientOptions& options, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json r = call_daemon(options, "reload");
    if (options.json) {
      out << r.dump() << "\n";
      return exit_code::ok;
    }
    const auto names = [](const nlohmann::json& list) {
      std::string text;
      for (const auto& n : list) text += (text.empty() ? "" : " ") + scalar_text(n);
      return text.empty() ? std::string("-") : text;
    };
    print_table(out, {},
                {{"generation", r.value("generation", nlohmann::json(0)).dump()},
                 {"skills", names(r.value("skills", nlohmann::json::array()))},
                 {"domains", names(r.value("domains", nlohmann::json::array()))}});
    const nlohmann::json skipped = r.value("skipped", nlohmann::json::array());
    for (const auto& s : skipped) out << "skipped: " << scalar_text(s) << "\n";
    return exit_code::ok;
  });
}

int run_load_command(const ClientOptions& options, const std::string& method, const std::string& params, int clients,
                     int requests, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json p = nlohmann::json::parse(params, nullptr, false);
    if (p.is_discarded() || !p.is_object())
      throw ClientFailure(exit_code::usage, "load: --params must be a JSON object, got '" + params + "'");
    connect(options);  // fail with exit code 3 up front if there is no daemon
    LoadConfig config;
    config.clients = clients;
    config.requests_per_client = requests;
    config.timeout_ms = options.timeout_ms;
    const LoadReport r = run_load(options.socket_path, config,
                                  [&](int, int, std::mt19937_64&) { return std::make_pair(method, p); });
    if (options.json) {
      out << r.to_json().dump() << "\n";
    } else {
      print_table(out, {},
                  {{"method", method},
                   {"clients", std::to_string(r.clients)},
                   {"requests", std::to_string(r.requests) + " (" + std::to_string(r.failed) + " failed)"},
                   {"throughput", fixed(r.throughput_per_s, 1) + " requests/s"},
                   {"latency", "p50 " + fixed(r.p50_ms, 3) + " ms, p90 " + fixed(r.p90_ms, 3) + " ms, p99 " +
                                   fixed(r.p99_ms, 3) + " ms"}});
      for (const auto& e : r.first_errors) out << "error: " << e << "\n";
    }
    return r.failed == 0 ? exit_code::ok : exit_code::server_error;
  });
}

int run_raw(const ClientOptions& options, const std::string& method, std::istream& in, std::ostream& out,
            std::ostream& err) {
  return guarded(err, [&] {
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const bool blank = text.find_first_not_of(" \t\r\n") == std::string::npos;
    nlohmann::json request;
    if (!method.empty()) {
      nlohmann::json params = blank ? nlohmann::json::object() : nlohmann::json::parse(text, nullptr, false);
      if (params.is_discarded() || !(params.is_object() || params.is_array()))
        throw ClientFailure(exit_code::usage, "raw " + method + ": stdin must hold the params as a JSON object");
      request = {{"jsonrpc", "2.0"}, {"id", 1}, {"method", method}, {"params", params}};
    } else {
      if (blank) throw ClientFailure(exit_code::usage, "raw: stdin is empty; give a JSON request or a METHOD");
      request = nlohmann::json::parse(text, nullptr, false);
      if (request.is_discarded()) throw ClientFailure(exit_code::usage, "raw: stdin is not valid JSON");
    }
    RpcClient client = connect(options);
    try {
      client.send_line(request.dump());
      if (is_notification(request)) {
        client.finish();  // returns once the daemon has handled it
        return exit_code::ok;
      }
      const nlohmann::json response = nlohmann::json::parse(client.read_line(), nullptr, false);
      if (response.is_discarded()) throw TransportError("the daemon sent a line that is not JSON");
      out << response.dump(2) << "\n";
      return has_error(response) ? exit_code::server_error : exit_code::ok;
    } catch (const TransportError& e) {
      throw ClientFailure(exit_code::no_reply, std::string("raw: ") + e.what());
    }
  });
}

}  // namespace lsp::planner
