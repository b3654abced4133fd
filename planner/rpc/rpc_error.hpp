#pragma once
// JSON-RPC 2.0 error codes, the exceptions handlers throw to pick one, and the single function that
// maps any exception to the error object put on the wire.

#include <exception>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// Wire error codes. The -327xx/-326xx ones are fixed by the JSON-RPC 2.0 specification; the -320xx
/// ones are ours (the spec reserves -32000…-32099 for implementation-defined server errors).
namespace rpc_code {
inline constexpr int parse_error = -32700;       ///< the line is not JSON
inline constexpr int invalid_request = -32600;   ///< JSON, but not a valid request object
inline constexpr int method_not_found = -32601;  ///< no handler registered under that name
inline constexpr int invalid_params = -32602;    ///< a parameter is missing, of the wrong type or out of range
inline constexpr int internal_error = -32603;    ///< a bug or resource failure on our side
inline constexpr int deadline_exceeded = -32000; ///< the request's deadline passed before it finished
inline constexpr int not_ready = -32001;         ///< the method exists but what it needs is not loaded
inline constexpr int cancelled = -32002;         ///< the request was abandoned (client gone, daemon forced down)
inline constexpr int reload_failed = -32003;     ///< reload failed; the previous state is still served
inline constexpr int server_busy = -32004;       ///< too many connections; try again later
}  // namespace rpc_code

/// An error with an explicit wire code; `data` (optional) is sent as the error object's "data".
class RpcError : public std::runtime_error {
 public:
  RpcError(int code, const std::string& message, nlohmann::json data = nullptr)
      : std::runtime_error(message), code_(code), data_(std::move(data)) {}
  int code() const { return code_; }
  const nlohmann::json& data() const { return data_; }

 private:
  int code_;
  nlohmann::json data_;
};

/// A request parameter is missing or bad; `field` is its dotted path inside params (e.g. "target").
class InvalidParams : public RpcError {
 public:
  InvalidParams(const std::string& field, const std::string& message)
      : RpcError(rpc_code::invalid_params, "invalid params: " + field + ": " + message,
                 nlohmann::json{{"field", field}}),
        field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// What goes into a response's "error" member.
struct RpcErrorInfo {
  int code = rpc_code::internal_error;
  std::string message;
  nlohmann::json data = nullptr;  ///< null means "no data member"
};

/// The one place exception types become wire codes: RpcError keeps its code; std::invalid_argument,
/// std::out_of_range and std::domain_error (how libraries report bad caller input) become
/// invalid_params; anything else, including nlohmann::json exceptions escaping a handler that did not
/// validate its input, is internal_error.
RpcErrorInfo error_from_exception(std::exception_ptr error);

/// The error object {"code", "message"[, "data"]}.
nlohmann::json to_json(const RpcErrorInfo& info);

}  // namespace lsp::planner
