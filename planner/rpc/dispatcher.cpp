#include "planner/rpc/dispatcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "planner/rpc/params.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "planner/rpc/wire_text.hpp"

namespace lsp::planner {

namespace {

double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

// Client-supplied text quoted back in a message is cut so that a huge name cannot bloat the reply.
constexpr std::size_t max_quote = 64;
std::string quoted(const std::string& s) {
  return "'" + (s.size() <= max_quote ? s : utf8_prefix(s, max_quote) + "...") + "'";
}

// Params the dispatcher reads for every method; handlers never see them.
constexpr const char* deadline_field = "deadline_ms";

// Numbers beyond 2^53 in magnitude are not all representable as doubles: such an id (an integer
// literal wider than 64 bits arrives as one) could not be echoed as the value that was sent.
constexpr double exact_float_limit = 9007199254740992.0;

// Deepest [ / { nesting in the text, brackets inside strings ignored; stops counting past `limit`.
int nesting_depth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char ch : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (ch == '\\') {
        escaped = true;
      } else if (ch == '"') {
        in_string = false;
      }
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
  return deepest;
}


}  // namespace

double RequestContext::remaining_ms() const {
  if (deadline == SteadyClock::time_point::max()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double, std::milli>(deadline - SteadyClock::now()).count();
}

void RequestContext::notify(const std::string& method, const nlohmann::json& params) const {
  if (sink == nullptr || !*sink || id.is_null()) return;
  (*sink)(wire_text({{"jsonrpc", "2.0"}, {"method", method}, {"params", params}}));
}

void RequestContext::check() const {
  if (cancel_requested()) throw RpcError(rpc_code::cancelled, "request cancelled");
  if (expired()) {
    const double late_ms = -remaining_ms();
    throw RpcError(rpc_code::deadline_exceeded,
                   "deadline exceeded (" + std::to_string(static_cast<long long>(late_ms)) + " ms late)");
  }
}

Dispatcher::Dispatcher(DispatcherConfig config) : config_(config), stats_(config.stats_window) {
  if (config.default_deadline_ms < 1 || config.default_deadline_ms > max_deadline_ms)
    throw std::invalid_argument(outside_message("default_deadline_ms", config.default_deadline_ms, 1, max_deadline_ms));
}

void Dispatcher::add(const std::string& method, Handler handler, MethodLimits limits) {
  if (frozen_) throw std::logic_error("Dispatcher::add('" + method + "'): the table is frozen once serving starts");
  if (method.empty()) throw std::invalid_argument("Dispatcher::add: method name must not be empty");
  if (!handler) throw std::invalid_argument("Dispatcher::add('" + method + "'): empty handler");
  if (limits.max_deadline_ms < 1 || limits.max_deadline_ms > max_deadline_ms)
    throw std::invalid_argument("Dispatcher::add('" + method + "'): " + outside_message("max_deadline_ms", limits.max_deadline_ms, 1, max_deadline_ms));
  if (!handlers_.emplace(method, Method{std::move(handler), limits}).second)
    throw std::invalid_argument("Dispatcher::add: method '" + method + "' is already registered");
}

std::vector<std::string> Dispatcher::methods() const {
  std::vector<std::string> names;
  for (const auto& [name, handler] : handlers_) names.push_back(name);
  return names;
}

nlohmann::json Dispatcher::error_response(const nlohmann::json& id, int code, const std::string& message) const {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", to_json(RpcErrorInfo{code, message, nullptr})}};
}

std::string Dispatcher::oversize_response(std::size_t limit) const {
  stats_.record("", rpc_code::invalid_request, 0.0);
  return error_response(nullptr, rpc_code::invalid_request,
                        "message exceeds the limit of " + std::to_string(limit) +
                            " bytes; it was discarded up to its newline")
      .dump();
}

std::optional<std::string> Dispatcher::handle_line(std::string_view line, SteadyClock::time_point received,
                                                   const std::atomic<bool>* cancelled, const NotificationSink& sink) const {
  // JSON text never holds a raw NUL, and the parser would stop at one and run what came before it.
  if (const auto nul = line.find('\0'); nul != std::string_view::npos) {
    stats_.record("", rpc_code::parse_error, ms_since(received));
    return wire_text(error_response(nullptr, rpc_code::parse_error,
                                    "parse error: NUL byte at offset " + std::to_string(nul) +
                                        " of the line (JSON text cannot contain one)"));
  }
  if (nesting_depth(line, max_nesting) > max_nesting) {
    stats_.record("", rpc_code::invalid_request, ms_since(received));
    return wire_text(error_response(nullptr, rpc_code::invalid_request,
                                    "invalid request: nested deeper than " + std::to_string(max_nesting) + " levels"));
  }
  nlohmann::json doc = nlohmann::json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    stats_.record("", rpc_code::parse_error, ms_since(received));
    spdlog::debug("parse error on a {}-byte line", line.size());
    return wire_text(error_response(nullptr, rpc_code::parse_error, "parse error: the line is not valid JSON"));
  }
  if (!doc.is_array()) {
    auto response = handle_request(doc, received, cancelled, sink);
    if (!response) return std::nullopt;
    return wire_text(*response);
  }
  if (doc.empty()) {
    stats_.record("", rpc_code::invalid_request, ms_since(received));
    return wire_text(error_response(nullptr, rpc_code::invalid_request, "invalid request: empty batch"));
  }
  nlohmann::json responses = nlohmann::json::array();
  for (const auto& request : doc) {
    auto response = handle_request(request, received, cancelled, sink);
    if (response) responses.push_back(std::move(*response));
  }
  if (responses.empty()) return std::nullopt;
  return wire_text(responses);
}

std::optional<nlohmann::json> Dispatcher::handle_request(const nlohmann::json& request,
                                                         SteadyClock::time_point received,
                                                         const std::atomic<bool>* cancelled,
                                                         const NotificationSink& sink) const {
  nlohmann::json id = nullptr;
  bool has_id = false;
  std::string method;  // set once it names a registered method, for the statistics
  try {
    if (!request.is_object())
      throw RpcError(rpc_code::invalid_request,
                     std::string("invalid request: a request must be a JSON object, got ") + request.type_name());
    if (const auto it = request.find("id"); it != request.end()) {
      if (!(it->is_string() || it->is_number() || it->is_null()))
        throw RpcError(rpc_code::invalid_request,
                       std::string("invalid request: id must be a string, a number or null, got ") + it->type_name());
      if (it->is_number_float() && !(std::abs(it->get<double>()) < exact_float_limit))
        throw RpcError(rpc_code::invalid_request,
                       "invalid request: id " + it->dump() +
                           " is a number too large to be echoed exactly (integers up to 64 bits are); send it as a string");
      id = *it;
      has_id = true;
    }
    const auto version = request.find("jsonrpc");
    if (version == request.end() || !version->is_string() || *version != "2.0")
      throw RpcError(rpc_code::invalid_request,
                     "invalid request: jsonrpc must be \"2.0\", got " +
                         (version == request.end() ? std::string("nothing") : version->dump()));
    const auto name = request.find("method");
    if (name == request.end()) throw RpcError(rpc_code::invalid_request, "invalid request: method is missing");
    if (!name->is_string())
      throw RpcError(rpc_code::invalid_request,
                     std::string("invalid request: method must be a string, got ") + name->type_name());
    static const nlohmann::json no_params = nlohmann::json::object();
    const nlohmann::json* params = &no_params;
    if (const auto it = request.find("params"); it != request.end()) {
      if (!it->is_object() && !it->is_array())
        throw RpcError(rpc_code::invalid_request,
                       std::string("invalid request: params must be an object or an array, got ") + it->type_name());
      params = &*it;
    }
    const auto& method_name = name->get_ref<const std::string&>();
    const auto handler = handlers_.find(method_name);
    if (handler == handlers_.end())
      throw RpcError(rpc_code::method_not_found, "method not found: " + quoted(method_name),
                     nlohmann::json{{"method", utf8_prefix(method_name, max_quote)}});
    method = method_name;
    if (params->is_array())
      throw InvalidParams("params", "by-position (array) parameters are not supported; pass an object");

    const MethodLimits& limits = handler->second.limits;

    RequestContext ctx;
    ctx.received = received;
    ctx.cancelled = cancelled;
    ctx.id = id;
    ctx.sink = &sink;
    const double deadline_ms = optional_param<double>(
        *params, deadline_field, std::min(config_.default_deadline_ms, limits.max_deadline_ms));
    if (!(deadline_ms > 0.0 && deadline_ms <= limits.max_deadline_ms))
      throw InvalidParams(deadline_field, outside_text(deadline_ms, 0, limits.max_deadline_ms, true));
    ctx.deadline = received + std::chrono::duration_cast<SteadyClock::duration>(
                                  std::chrono::duration<double, std::milli>(deadline_ms));
    ctx.check();  // it may have waited in the queue past its deadline, or its client may be gone

    // The handler sees its own params only: the deadline is the context's.
    nlohmann::json own_params;
    if (params->contains(deadline_field)) {
      own_params = *params;
      own_params.erase(deadline_field);
      params = &own_params;
    }
    nlohmann::json result = handler->second.handler(*params, ctx);
    stats_.record(method, 0, ms_since(received));
    if (!has_id) return std::nullopt;
    return nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
  } catch (...) {
    const RpcErrorInfo info = error_from_exception(std::current_exception());
    stats_.record(method, info.code, ms_since(received));
    if (info.code == rpc_code::internal_error) {
      spdlog::error("{}: {}", method.empty() ? std::string("request") : method, info.message);
    } else {
      spdlog::debug("{}: error {}: {}", method.empty() ? std::string("request") : method, info.code, info.message);
    }
    // Notifications never get a reply, but a malformed request does (with id null if it had none):
    // the sender could not have meant it as a notification.
    if (!has_id && info.code != rpc_code::invalid_request) return std::nullopt;
    return nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"error", to_json(info)}};
  }
}

}  // namespace lsp::planner
