// lsp-plan: command-line client of lsp-plannerd. Exit codes: 0 ok, 1 the daemon answered with an
// error, 2 bad flags or input, 3 cannot connect, 4 no reply in time or the connection broke, 5 no
// solution reached the target (plan) or the executed plan did not (verify).

#include <iostream>

#include <CLI/CLI.hpp>

#include "planner/client/plan_client.hpp"

int main(int argc, char** argv) {
  using namespace lsp::planner;
  CLI::App app{"lsp-plan: asks lsp-plannerd for plans, skills, domains and status over its Unix socket.\n"
               "Exit codes: 0 ok, 1 the daemon replied with an error, 2 bad flags or input, 3 cannot connect, "
               "4 no reply within --timeout-ms or the connection broke, 5 plan: no solution reached the target / "
               "verify: the executed plan did not."};
  app.require_subcommand(1);
  app.fallthrough();  // --socket and --timeout-ms may follow the subcommand
  ClientOptions options;
  app.add_option("--socket", options.socket_path, "Path of lsp-plannerd's socket (or env LSP_PLANNERD_SOCKET)")
      ->envname("LSP_PLANNERD_SOCKET")->required();
  app.add_option("--timeout-ms", options.timeout_ms, "How long to wait for the reply, in ms, 1-3600000")
      ->check(CLI::Range(1, 3'600'000))->capture_default_str();
  app.add_option("--wait-ms", options.connect_wait_ms, "Keep retrying to connect for this long, in ms, 0-3600000 "
                                                       "(0: one attempt); for scripts that just started the daemon")
      ->check(CLI::Range(0, 3'600'000))->capture_default_str();

  auto* status = app.add_subcommand("status", "Uptime, requests served, errors, latency percentiles");
  status->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* skills = app.add_subcommand("skills", "Loaded skill models with their metadata and metrics");
  skills->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* domains = app.add_subcommand("domains", "Loaded PDDL domains");
  domains->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* reload = app.add_subcommand("reload", "Load the store and the domains again (the old state stays if it fails)");
  reload->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  std::string load_method = "status", load_params = "{}";
  int load_clients = 16, load_requests = 100;
  auto* load = app.add_subcommand("load", "Load test: concurrent clients send the same request back to back; "
                                          "prints throughput (requests/s) and round-trip latency percentiles");
  load->add_option("--method", load_method, "Method to call")->capture_default_str();
  load->add_option("--params", load_params, "Its params, a JSON object")->capture_default_str();
  load->add_option("--clients", load_clients, "Concurrent connections, 1-1024")
      ->check(CLI::Range(1, 1024))->capture_default_str();
  load->add_option("--requests", load_requests, "Requests per client, 1-10000000")
      ->check(CLI::Range(1, 10'000'000))->capture_default_str();
  load->add_flag("--json", options.json, "Print the report as JSON");
  std::string raw_method;
  auto* raw = app.add_subcommand("raw", "Send a request read from stdin and print the whole response. Without "
                                        "METHOD stdin is a complete JSON-RPC request (or batch), sent unchanged; "
                                        "with METHOD stdin holds its params (empty: none)");
  raw->add_option("METHOD", raw_method, "Method to call with stdin as params");
  PlanCommand plan_command;
  PlanArgs& pa = plan_command.args;
  const auto add_request_flags = [&](CLI::App* sub) {
    sub->add_option("--domain", pa.domain, "Domain to plan in, as `lsp-plan domains` lists it (npm, ppm, pm)")->required();
    sub->add_option("--target", pa.target,
                    "Target object pose x,y,z,roll,pitch,yaw in m and rad (angles may be written pi/2, -3pi/4; _ leaves "
                    "an entry unscored), e.g. 0.5,0.2,0.06,pi/2,0,0");
    sub->add_option("--target-tool", pa.target_tool, "Target tool pose x,y,yaw in m and rad (domains with a tool: pm); _ = not scored");
    sub->add_option("--initial", pa.initial, "Initial object pose x,y,z,roll,pitch,yaw in m and rad (default: the domain's geometry.json)");
    sub->add_option("--initial-ee", pa.initial_ee, "Initial end-effector pose x,y,z,roll,pitch,yaw in m and rad (default: the domain's)");
    sub->add_option("--initial-tool", pa.initial_tool, "Initial tool pose x,y,yaw in m and rad (pm; default: the domain's)");
    sub->add_option("--solutions", pa.solutions, "Distinct solutions to return, 1-100 (default: the daemon's, 5)");
    sub->add_option("--max-iterations", pa.max_iterations, "MCTS iterations, 1-1000000 (default: the daemon's, 100)");
    sub->add_option("--seed", pa.seed, "Seed of every random choice of the planner (and of verify's noise), >= 0 (default 0)");
    sub->add_option("--optimizer", pa.optimizer, "Subgoal optimiser: cem-md, shooting or ttgo (default cem-md)");
    sub->add_option("--deadline-ms", pa.deadline_ms, "Planning deadline in ms, (0, 3600000] (default: the daemon's --default-deadline-ms)");
    sub->add_flag("--no-converge", pa.no_converge,
                  "Return each solution's first subgoals that reach the target (final error < 0.01) instead of resuming CEM-MD to "
                  "convergence: faster, slightly lower objective (default: converge)");
    sub->add_flag("--explain", pa.explain,
                  "Explain the result even when solutions were found: per skeleton family tried or screened out, the outcome and its "
                  "cause with the numbers (a plan without solutions is always explained)");
    sub->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  };
  auto* plan = app.add_subcommand("plan", "Plan to a target: prints each solution as a numbered skeleton with its subgoals "
                                          "(object pose in m and degrees, tool pose, skill value V_k), objective and final "
                                          "error. Exit 5 if no solution reached the target");
  add_request_flags(plan);
  plan->add_flag("--verify", pa.verify, "Also verify every solution by rollouts of the skill policies (the 'verified' field)");
  plan->add_flag("--progress", plan_command.progress,
                 "Print each new solution and each improvement of one as the daemon reports it (time in ms since the plan began, "
                 "skeleton, objective, final error), then the result; with --json each report is one JSON line before it");
  plan->add_option("--svg", plan_command.svg_path, "Write a drawing of the plans to this SVG file: top view of the scene with the "
                                                   "object at the start, every subgoal and the target, side view of flips and lifts");
  auto* verify = app.add_subcommand("verify", "Verify one solution by rolling the skill policies out in simulation: prints per-step "
                                              "success and residual and the executed final error. The solution is planned now with "
                                              "the same flags as plan, or read with --plan. Exit 5 if it is not verified");
  add_request_flags(verify);
  verify->add_option("--plan", plan_command.plan_file, "File holding the output of `lsp-plan plan --json` to take the solution from "
                                                       "(default: plan now)");
  verify->add_option("--solution", plan_command.solution, "Which solution to verify, 1-based, 1-100")
      ->check(CLI::Range(1, 100))->capture_default_str();
  verify->add_option("--steps", plan_command.steps, "Simulation steps per skill segment, 1-20000 (the daemon's limit; default: "
                                                     "the daemon's, 500)")
      ->check(CLI::Range(1, 20'000));
  verify->add_option("--observation-noise", plan_command.observation_noise,
                     "Standard deviation of Gaussian noise on every observed state, m and rad, 0-1 (default 0)")
      ->check(CLI::Range(0.0, 1.0));
  verify->add_option("--disturbance-m", plan_command.disturbance_m,
                     "Push disturbance along each position axis, m, -1 to 1 (default: none); with --disturbance-step")
      ->check(CLI::Range(-1.0, 1.0));
  verify->add_option("--disturbance-step", plan_command.disturbance_step,
                     "Simulation step of every segment at which the disturbance acts, -1 (none) to 10000000")
      ->check(CLI::Range(-1, 10'000'000));

  ExecuteCommand exec_command;
  auto* execute = app.add_subcommand("execute", "Plan, then execute one solution in MuJoCo: each step's skill policy runs closed-loop "
                                                "at 100 Hz on the simulated scene (500 Hz physics), with optional model mismatch, "
                                                "observation noise, a push on the object and replanning. Prints per-step success, "
                                                "residual, duration and distance from the plan, the replans and the executed final "
                                                "error. Exit 5 if the execution did not reach the target");
  {
    PlanArgs& ea = exec_command.args;
    execute->add_option("--domain", ea.domain, "Domain to plan in, as `lsp-plan domains` lists it (npm, ppm, pm)")->required();
    execute->add_option("--target", ea.target, "Target object pose x,y,z,roll,pitch,yaw in m and rad (_ = not scored)");
    execute->add_option("--target-tool", ea.target_tool, "Target tool pose x,y,yaw in m and rad (pm)");
    execute->add_option("--initial", ea.initial, "Initial object pose x,y,z,roll,pitch,yaw in m and rad (default: the domain's)");
    execute->add_option("--initial-ee", ea.initial_ee, "Initial end-effector pose in m and rad (default: the domain's)");
    execute->add_option("--initial-tool", ea.initial_tool, "Initial tool pose x,y,yaw in m and rad (pm; default: the domain's)");
    execute->add_option("--solutions", ea.solutions, "Solutions the planner looks for, 1-100 (default: the daemon's, 5)");
    execute->add_option("--seed", ea.seed, "Planner seed, >= 0 (default 0)");
    execute->add_option("--deadline-ms", ea.deadline_ms, "Deadline of planning and execution together, ms (default: the daemon's)");
    execute->add_option("--solution", exec_command.solution, "Which solution to execute, 1-based, 1-100")
        ->check(CLI::Range(1, 100))->capture_default_str();
    execute->add_option("--friction-scale", exec_command.friction_scale, "Multiply every contact friction, (0, 10] (default 1)");
    execute->add_option("--mass-scale", exec_command.mass_scale, "Multiply the object's and hook's mass, (0, 10] (default 1)");
    execute->add_option("--observation-noise", exec_command.observation_noise,
                        "Std. dev. of Gaussian noise on observed positions (m) and angles (rad), 0-0.1 (default 0)");
    execute->add_option("--push-force", exec_command.push_force, "Push the object with this force fx,fy,fz in N (|f| <= 100; default none)");
    execute->add_option("--push-start", exec_command.push_start_s, "... starting at this execution time, s")->capture_default_str();
    execute->add_option("--push-duration", exec_command.push_duration_s, "... for this long, s, 0-60")->capture_default_str();
    execute->add_option("--perturbation-seed", exec_command.perturbation_seed, "Seed of the observation noise, >= 0 (default 0)");
    execute->add_option("--replan", exec_command.replan, "New plans adopted at most when the scene is off the plan by more than the domain's "
                                                         "replan_error, 0-20 (0: off)")
        ->check(CLI::Range(0, 20))->capture_default_str();
    execute->add_option("--horizon", exec_command.horizon_s, "Longest a skill segment may run, simulated s, (0, 600] (default 20)");
    execute->add_option("--svg", exec_command.svg_path, "Write the executed trajectory (object footprint and hand path per skill, "
                                                        "disturbance marked; top and side views) to this SVG file");
    execute->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  }
  std::string scene_domain;
  auto* scene = app.add_subcommand("scene", "Print the MuJoCo model (MJCF) of a domain's scene, for MuJoCo's own viewer");
  scene->add_option("--domain", scene_domain, "Domain (npm, ppm, pm)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line naming the flag and what it accepts (CLI11's message), then exit 2.
    std::cerr << "lsp-plan: " << e.what() << " (see lsp-plan " << (plan->parsed() ? "plan " : verify->parsed() ? "verify " : execute->parsed() ? "execute " : "")
              << "--help)\n";
    return exit_code::usage;
  }
  if (status->parsed()) return run_status(options, std::cout, std::cerr);
  if (skills->parsed()) return run_skills(options, std::cout, std::cerr);
  if (domains->parsed()) return run_domains(options, std::cout, std::cerr);
  if (reload->parsed()) return run_reload(options, std::cout, std::cerr);
  if (load->parsed())
    return run_load_command(options, load_method, load_params, load_clients, load_requests, std::cout, std::cerr);
  if (raw->parsed()) return run_raw(options, raw_method, std::cin, std::cout, std::cerr);
  if (plan->parsed()) return run_plan(options, plan_command, std::cout, std::cerr);
  if (verify->parsed()) return run_verify(options, plan_command, std::cout, std::cerr);
  if (execute->parsed()) return run_execute(options, exec_command, std::cout, std::cerr);
  if (scene->parsed()) return run_scene(options, scene_domain, std::cout, std::cerr);
  return exit_code::usage;
}
