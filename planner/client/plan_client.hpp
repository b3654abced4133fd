#pragma once
// The lsp-plan subcommands: each sends one request to lsp-plannerd and prints the reply for people
// or, with --json, exactly as the daemon sent its result; each returns the process exit code.

#include <functional>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/client/plan_args.hpp"

namespace lsp::planner {

/// lsp-plan's exit codes.
namespace exit_code {
inline constexpr int ok = 0;
inline constexpr int server_error = 1;    ///< the daemon answered with a JSON-RPC error
inline constexpr int usage = 2;           ///< bad flags or bad input on stdin
inline constexpr int cannot_connect = 3;  ///< no daemon at the socket path
inline constexpr int no_reply = 4;        ///< connected, but the reply did not come in time or the link broke
inline constexpr int not_reached = 5;     ///< plan: no solution reached the target; verify: the rollout did not
}  // namespace exit_code

struct ClientOptions {
  /// The daemon's socket path; required.
  std::string socket_path;
  /// Limit on waiting for the reply, in ms; [1, 3600000].
  int timeout_ms = 30000;
  /// Keep retrying to connect for this long (for scripts that have just started the daemon), in ms;
  /// [0, 3600000], 0 = one attempt.
  int connect_wait_ms = 0;
  /// Print the daemon's result JSON unchanged instead of the human table.
  bool json = false;
};

/// A failure to report on stderr with this exit code.
class ClientFailure : public std::runtime_error {
 public:
  ClientFailure(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// Calls `method` on the daemon and returns the result; throws ClientFailure (server_error with the
/// daemon's code and message, cannot_connect, or no_reply). Notifications that arrive before the
/// reply go to `on_notification` (ignored without one).
nlohmann::json call_daemon(const ClientOptions& options, const std::string& method,
                           const nlohmann::json& params = nlohmann::json::object(),
                           const std::function<void(const nlohmann::json&)>& on_notification = {});

/// Rows printed under a header (none if `header` is empty) with every column padded to its widest cell
/// (two spaces between).
void print_table(std::ostream& out, const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows);

/// What `lsp-plan plan` and `lsp-plan verify` are asked to do beyond ClientOptions.
struct PlanCommand {
  /// The plan request's flags.
  PlanArgs args;
  /// Write the drawing of the plan (plan_svg.hpp) to this file; empty: none.
  std::string svg_path;
  /// verify: a `plan --json` output (or a whole JSON-RPC response to `plan`) to take the solution
  /// from; empty: ask the daemon to plan first with `args`.
  std::string plan_file;
  /// plan: print each plan.progress notification (new solution, improvement) as it arrives.
  bool progress = false;
  /// verify: which solution, 1-based; [1, 100].
  int solution = 1;
  /// verify: simulation steps per skill segment; unset: the daemon's (500); [1, 20000].
  std::optional<int> steps;
  /// verify: standard deviation of Gaussian noise on every observed state (m, rad); unset: 0; [0, 1].
  std::optional<double> observation_noise;
  /// verify: push disturbance of this many m along each position axis; unset: none; [-1, 1].
  std::optional<double> disturbance_m;
  /// verify: ... at this step of every segment; unset: none (-1); [-1, 1e7].
  std::optional<int> disturbance_step;
};

/// Plans and prints every solution (plan_format.hpp) or, with --json, the result unchanged; writes
/// the SVG when asked. With command.progress each plan.progress notification is printed as it
/// arrives (a line of text, or its params as one JSON line with --json) before the result. Exit 0
/// with a solution, not_reached without one.
int run_plan(const ClientOptions& options, const PlanCommand& command, std::ostream& out, std::ostream& err);
/// Verifies one solution (planned now or read from plan_file) by policy rollouts in the daemon and
/// prints per-step success and the final error. Exit 0 if verified, not_reached if not.
int run_verify(const ClientOptions& options, const PlanCommand& command, std::ostream& out, std::ostream& err);

/// What `lsp-plan execute` is asked beyond the plan flags.
struct ExecuteCommand {
  PlanArgs args;
  /// Which solution to execute, 1-based; [1, 100].
  int solution = 1;
  /// The `execute` request's own fields (planner/execution/execute_request.hpp), as given.
  std::optional<double> friction_scale, mass_scale, observation_noise, horizon_s;
  std::optional<long long> perturbation_seed;
  /// Push on the object: "fx,fy,fz" N; at push_start_s for push_duration_s.
  std::string push_force;
  double push_start_s = 1.0;
  double push_duration_s = 0.5;
  /// New plans adopted at most (attempts that find none do not count), [0, 20].
  int replan = 0;
  /// Write the executed trajectory drawing (execute_svg.hpp) here; empty: none.
  std::string svg_path;
};

/// Plans and executes one solution in MuJoCo (the daemon's `execute`), prints the per-step table
/// (success, residual, duration, distance from the plan), the replans and the executed final error,
/// or with --json the result; writes the SVG when asked. Exit 0 if the execution reached the target,
/// not_reached if not.
int run_execute(const ClientOptions& options, const ExecuteCommand& command, std::ostream& out, std::ostream& err);
/// Prints the MuJoCo model (MJCF) of a domain's scene.
int run_scene(const ClientOptions& options, const std::string& domain, std::ostream& out, std::ostream& err);

int run_status(const ClientOptions& options, std::ostream& out, std::ostream& err);
int run_skills(const ClientOptions& options, std::ostream& out, std::ostream& err);
int run_domains(const ClientOptions& options, std::ostream& out, std::ostream& err);
int run_reload(const ClientOptions& options, std::ostream& out, std::ostream& err);
/// `clients` concurrent connections each send `requests` calls of `method` with `params` (a JSON
/// object text) and the throughput and latency are printed; exit 1 if any request failed.
int run_load_command(const ClientOptions& options, const std::string& method, const std::string& params, int clients,
                     int requests, std::ostream& out, std::ostream& err);
/// method empty: `in` holds a whole request (or batch), sent unchanged; else `in` holds the params
/// (empty input means none) of a request to `method`. Prints the whole response, pretty; exit 1 if it
/// (or any batch element) is an error. A notification is sent without waiting for a reply.
int run_raw(const ClientOptions& options, const std::string& method, std::istream& in, std::ostream& out,
            std::ostream& err);

}  // namespace lsp::planner
