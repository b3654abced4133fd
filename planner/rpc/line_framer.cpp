#include "planner/rpc/line_framer.hpp"

#include <cstring>
#include <stdexcept>

namespace lsp::planner {

LineFramer::LineFramer(std::size_t max_line_bytes) : max_(max_line_bytes) {
  if (max_line_bytes == 0) throw std::invalid_argument("LineFramer: max_line_bytes must be >= 1, got 0");
}

void LineFramer::emit(std::string&& line, std::vector<Frame>& out) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) return;
  out.push_back(Frame{false, std::move(line)});
}

void LineFramer::feed(const char* data, std::size_t n, std::vector<Frame>& out) {
  const char* p = data;
  const char* end = data + n;
  while (p < end) {
    const auto* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (discarding_) {
      if (nl == nullptr) return;
      discarding_ = false;
      p = nl + 1;
      continue;
    }
    const std::size_t chunk = static_cast<std::size_t>((nl ? nl : end) - p);
    if (buffer_.size() + chunk > max_) {
      out.push_back(Frame{true, {}});
      buffer_.clear();
      buffer_.shrink_to_fit();  // an attacker's near-limit line should not stay allocated
      if (nl == nullptr) {
        discarding_ = true;
        return;
      }
      p = nl + 1;
      continue;
    }
    if (nl == nullptr) {
      buffer_.append(p, chunk);
      return;
    }
    std::string line;
    if (buffer_.empty()) {
      line.assign(p, chunk);
    } else {
      buffer_.append(p, chunk);
      line.swap(buffer_);
    }
    emit(std::move(line), out);
    p = nl + 1;
  }
}

}  // namespace lsp::planner
