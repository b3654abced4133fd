#include "planner/client/plan_client.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <sstream>
#include <thread>

#include "planner/bench/load_generator.hpp"
#include "planner/client/execute_svg.hpp"
#include "planner/client/plan_format.hpp"
#include "planner/client/plan_svg.hpp"
#include "planner/rpc/rpc_client.hpp"

namespace lsp::planner {

namespace {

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
  } catch (const std::exception& e) {  // a reply without the fields a subcommand reads
    err << "lsp-plan: unexpected reply from the daemon: " << e.what() << "\n";
    return exit_code::server_error;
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

std::string join_names(const nlohmann::json& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : " -> ") + n.get<std::string>();
  return s;
}

// The plan request for the flags; a bad flag is a usage error.
nlohmann::json checked_plan_request(const PlanArgs& args) {
  try {
    return plan_request(args);
  } catch (const std::invalid_argument& e) {
    throw ClientFailure(exit_code::usage, e.what());
  }
}

// The domain's geometry.json: from the daemon's `domains` reply, else from the domain directory the
// reply names (a daemon that does not serve it); null if neither has it.
nlohmann::json domain_geometry(const ClientOptions& options, const std::string& domain) {
  const nlohmann::json r = call_daemon(options, "domains", {{"name", domain}});
  if (!r.contains("domains") || !r["domains"].is_array() || r["domains"].empty()) return nullptr;
  const auto& d = r["domains"][0];
  if (d.contains("geometry") && d["geometry"].is_object()) return d["geometry"];
  if (d.contains("dir") && d["dir"].is_string()) {
    std::ifstream in(d["dir"].get<std::string>() + "/geometry.json");
    if (in) {
      const nlohmann::json g = nlohmann::json::parse(in, nullptr, false);
      if (!g.is_discarded()) return g;
    }
  }
  return nullptr;
}

// A malformed reply from the daemon (a field missing or of the wrong type).
ClientFailure bad_reply(const std::string& method, const std::exception& e) {
  return ClientFailure(exit_code::server_error, method + ": unexpected reply: " + e.what());
}

void write_text_file(const std::string& path, const std::string& text, const std::string& flag) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << text;
  if (!f) throw ClientFailure(exit_code::usage, flag + ": cannot write '" + path + "': " + std::strerror(errno));
}

std::string title_of(const nlohmann::json& request, const nlohmann::json& result) {
  std::string t = request.value("domain", std::string("?")) + ": plan to target";
  const nlohmann::json target = request.value("target", nlohmann::json::object());
  for (const auto& [part, values] : target.items()) {
    t += " " + part + " (";
    for (std::size_t i = 0; i < values.size(); ++i) {
      std::ostringstream v;
      if (values[i].is_number()) v << std::fixed << std::setprecision(i >= 3 || (part == "tool" && i == 2) ? 2 : 3) << values[i].get<double>();
      else v << "_";
      t += (i ? ", " : "") + v.str();
    }
    t += ")";
  }
  const std::size_t n = result.contains("solutions") && result["solutions"].is_array() ? result["solutions"].size() : 0;
  return t + ", " + std::to_string(n) + (n == 1 ? " solution" : " solutions") + " (m, rad)";
}

// Reads a `plan` result from a file: the result object itself or a whole JSON-RPC response.
nlohmann::json read_plan_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ClientFailure(exit_code::usage, "--plan: cannot read '" + path + "': " + std::strerror(errno));
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw ClientFailure(exit_code::usage, "--plan: '" + path + "' is not JSON (expected the output of lsp-plan plan --json)");
  if (j.is_object() && j.contains("result")) j = j["result"];
  if (!j.is_object() || !j.contains("solutions") || !j["solutions"].is_array())
    throw ClientFailure(exit_code::usage, "--plan: '" + path + "' has no 'solutions' array (expected the output of lsp-plan plan --json)");
  return j;
}

}  // namespace

nlohmann::json call_daemon(const ClientOptions& options, const std::string& method, const nlohmann::json& params,
                           const std::function<void(const nlohmann::json&)>& on_notification) {
  RpcClient client = connect(options);
  nlohmann::json response;
  try {
    response = client.call(method, params, on_notification);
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

int run_plan(const ClientOptions& options, const PlanCommand& command, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    nlohmann::json request = checked_plan_request(command.args);
    const bool human = !options.json;
    std::function<void(const nlohmann::json&)> on_progress;
    if (command.progress) {
      request["progress"] = true;
      on_progress = [&out, human](const nlohmann::json& n) {
        if (n.value("method", std::string()) != "plan.progress" || !n.contains("params")) return;
        if (human) print_progress(out, n["params"]);
        else out << n["params"].dump() << "\n";
        out.flush();  // as it arrives
      };
    }
    // Plan first: an unknown domain is then reported by `plan`, naming the field.
    const nlohmann::json result = call_daemon(options, "plan", request, on_progress);
    if (command.progress && human) out << "\n";
    const nlohmann::json geometry =
        human || !command.svg_path.empty() ? domain_geometry(options, command.args.domain) : nlohmann::json();
    try {
      if (human) print_plan(out, request, result, geometry);
      else out << result.dump() << "\n";
      if (!command.svg_path.empty()) {
        if (geometry.is_null())
          throw ClientFailure(exit_code::server_error, "--svg: the daemon sent no geometry for domain '" + command.args.domain + "'");
        write_text_file(command.svg_path,
                        plan_svg(geometry, initial_configuration(geometry, request), request["target"], result, title_of(request, result)),
                        "--svg");
        (human ? out : err) << (human ? "\n" : "lsp-plan: ") << "drawing: " << command.svg_path << "\n";
      }
      return result.at("solutions").empty() ? exit_code::not_reached : exit_code::ok;
    } catch (const ClientFailure&) {
      throw;
    } catch (const std::exception& e) {
      throw bad_reply("plan", e);
    }
  });
}

int run_verify(const ClientOptions& options, const PlanCommand& command, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json request = checked_plan_request(command.args);
    if (command.solution < 1 || command.solution > 100)
      throw ClientFailure(exit_code::usage, "--solution: expected an integer in [1, 100], got " + std::to_string(command.solution));
    const nlohmann::json plan = command.plan_file.empty() ? call_daemon(options, "plan", request) : read_plan_file(command.plan_file);
    const auto& solutions = plan.at("solutions");
    if (solutions.empty())
      throw ClientFailure(exit_code::not_reached, "verify: the plan has no solution to verify (none reached the target)");
    if (command.solution > static_cast<int>(solutions.size()))
      throw ClientFailure(exit_code::usage, "--solution: expected 1.." + std::to_string(solutions.size()) + " (the plan has " +
                                                std::to_string(solutions.size()) + "), got " + std::to_string(command.solution));
    const nlohmann::json& s = solutions[command.solution - 1];
    if (!s.contains("actions") || !s.contains("z"))
      throw ClientFailure(exit_code::usage, "verify: solution " + std::to_string(command.solution) + " has no 'actions' and 'z' to verify");
    nlohmann::json params{{"domain", request["domain"]}, {"target", request["target"]}, {"actions", s["actions"]}, {"z", s["z"]}};
    if (request.contains("initial")) params["initial"] = request["initial"];
    if (request.contains("seed")) params["seed"] = request["seed"];
    if (command.steps) params["steps"] = *command.steps;
    if (command.observation_noise) params["observation_noise"] = *command.observation_noise;
    if (command.disturbance_m) params["disturbance_m"] = *command.disturbance_m;
    if (command.disturbance_step) params["disturbance_step"] = *command.disturbance_step;
    const nlohmann::json result = call_daemon(options, "verify", params);
    try {
      if (options.json) {
        out << result.dump() << "\n";
      } else {
        std::string chain;
        for (const auto& a : s["actions"]) chain += (chain.empty() ? "" : " -> ") + a.get<std::string>();
        print_verification(out, command.args.domain + " solution " + std::to_string(command.solution) + " (" + chain + ")", result);
      }
      return result.at("verified").get<bool>() ? exit_code::ok : exit_code::not_reached;
    } catch (const std::exception& e) {
      throw bad_reply("verify", e);
    }
  });
}

int run_execute(const ClientOptions& options, const ExecuteCommand& command, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    nlohmann::json request = checked_plan_request(command.args);
    request["solution"] = command.solution;
    if (command.friction_scale) request["friction_scale"] = *command.friction_scale;
    if (command.mass_scale) request["mass_scale"] = *command.mass_scale;
    if (command.observation_noise) request["observation_noise"] = *command.observation_noise;
    if (command.horizon_s) request["horizon_s"] = *command.horizon_s;
    if (command.perturbation_seed) request["perturbation_seed"] = *command.perturbation_seed;
    if (!command.push_force.empty()) {
      nlohmann::json f;
      try {
        f = parse_pose(command.push_force, 3, "--push-force", "fx,fy,fz in N", false);
      } catch (const std::invalid_argument& e) {
        throw ClientFailure(exit_code::usage, e.what());
      }
      request["disturbance"] = {{"force", f}, {"start_s", command.push_start_s}, {"duration_s", command.push_duration_s}};
    }
    request["replan"] = command.replan;
    request["samples"] = !command.svg_path.empty() || options.json;
    const nlohmann::json r = call_daemon(options, "execute", request);
    try {
      if (options.json) {
        out << r.dump() << "\n";
      } else {
        const auto& plan = r.at("plan");
        out << "executed in MuJoCo: " << join_names(plan.at("actions")) << "\n";
        std::vector<std::vector<std::string>> rows;
        int k = 0;
        for (const auto& s : r.at("steps"))
          rows.push_back({std::to_string(++k), s.at("action").get<std::string>(), s.at("skill").get<std::string>(),
                          s.at("success").get<bool>() ? "yes" : "no", fixed_text(s.at("residual").get<double>(), 4),
                          fixed_text(s.at("duration_s").get<double>(), 2), fixed_text(s.at("off_plan").get<double>(), 4), std::to_string(s.at("plan").get<int>())});
        print_table(out, {"step", "action", "skill", "success", "residual", "time_s", "off_plan", "plan"}, rows);
        for (const auto& p : r.at("replans"))
          out << "replan after step " << p.at("after_step").get<int>() << " (off the plan by " << fixed_text(p.at("off_plan").get<double>(), 4)
              << "): " << (p.at("actions").empty() ? std::string("no plan found, kept the old one") : join_names(p.at("actions"))) << "\n";
        const double sim = r.at("sim_s").get<double>(), wall = r.at("wall_ms").get<double>();
        out << "final error " << fixed_text(r.at("final_error").get<double>(), 4) << " (planned " << fixed_text(plan.at("final_error").get<double>(), 4)
            << "): " << (r.at("success").get<bool>() ? "reached" : "not reached");
        if (!r.at("failure").get<std::string>().empty()) out << " (" << r.at("failure").get<std::string>() << ")";
        out << "\nsimulated " << fixed_text(sim, 2) << " s in " << fixed_text(wall, 0) << " ms of wall time (" << fixed_text(sim / std::max(wall * 1e-3, 1e-9), 1)
            << "x real time)\n";
      }
      if (!command.svg_path.empty()) {
        write_text_file(command.svg_path, execute_svg(r, command.args.domain + ": executed plan"), "--svg");
        (options.json ? err : out) << (options.json ? "lsp-plan: " : "") << "drawing: " << command.svg_path << "\n";
      }
      return r.at("success").get<bool>() ? exit_code::ok : exit_code::not_reached;
    } catch (const ClientFailure&) {
      throw;
    } catch (const std::exception& e) {
      throw bad_reply("execute", e);
    }
  });
}

int run_scene(const ClientOptions& options, const std::string& domain, std::ostream& out, std::ostream& err) {
  return guarded(err, [&] {
    const nlohmann::json r = call_daemon(options, "scene", {{"domain", domain}});
    out << r.at("mjcf").get<std::string>();
    return exit_code::ok;
  });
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
        {"uptime", fixed_text(r.at("uptime_s").get<double>(), 1) + " s"},
        {"requests", r.at("requests").dump() + " (" + r.at("errors").dump() + " errors)"},
        {"latency", "p50 " + fixed_text(lat.at("p50").get<double>(), 3) + " ms, p90 " + fixed_text(lat.at("p90").get<double>(), 3) +
                        " ms, p99 " + fixed_text(lat.at("p99").get<double>(), 3) + " ms over the last " +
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
                   {"throughput", fixed_text(r.throughput_per_s, 1) + " requests/s"},
                   {"latency", "p50 " + fixed_text(r.p50_ms, 3) + " ms, p90 " + fixed_text(r.p90_ms, 3) + " ms, p99 " +
                                   fixed_text(r.p99_ms, 3) + " ms"}});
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
