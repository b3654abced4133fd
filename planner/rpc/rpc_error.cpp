#include "planner/rpc/rpc_error.hpp"

namespace lsp::planner {

RpcErrorInfo error_from_exception(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const RpcError& e) {
    return {e.code(), e.what(), e.data()};
  } catch (const nlohmann::json::exception& e) {
    // Handlers are meant to read params through the helpers in params.hpp, which name the field; a
    // raw json exception escaping means a handler skipped that, so it is our bug, not the caller's.
    return {rpc_code::internal_error, std::string("internal error: ") + e.what(), nullptr};
  } catch (const std::invalid_argument& e) {
    return {rpc_code::invalid_params, std::string("invalid params: ") + e.what(), nullptr};
  } catch (const std::out_of_range& e) {
    return {rpc_code::invalid_params, std::string("invalid params: ") + e.what(), nullptr};
  } catch (const std::domain_error& e) {
    return {rpc_code::invalid_params, std::string("invalid params: ") + e.what(), nullptr};
  } catch (const std::bad_alloc&) {
    return {rpc_code::internal_error, "internal error: out of memory", nullptr};
  } catch (const std::exception& e) {
    return {rpc_code::internal_error, std::string("internal error: ") + e.what(), nullptr};
  } catch (...) {
    return {rpc_code::internal_error, "internal error: unknown exception", nullptr};
  }
}

nlohmann::json to_json(const RpcErrorInfo& info) {
  nlohmann::json j{{"code", info.code}, {"message", info.message}};
  if (!info.data.is_null()) j["data"] = info.data;
  return j;
}

}  // namespace lsp::planner
