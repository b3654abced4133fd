#pragma once
// Splits a byte stream into newline-terminated lines with a size limit. It only finds newlines: it
// knows nothing of JSON.
//
// Oversize policy: as soon as a line grows past the limit the framer emits one `oversize` frame,
// drops what it buffered and discards input up to the next newline, so an oversize message is never
// held whole; the connection stays usable for the next line. A trailing "\r" is stripped; empty lines
// are skipped (no frame).

#include <cstddef>
#include <string>
#include <vector>

namespace lsp::planner {

/// One framing event: a complete line (without its newline), or the notice that a line was too long.
struct Frame {
  bool oversize = false;
  std::string line;  ///< empty for oversize frames
};

class LineFramer {
 public:
  /// max_line_bytes: longest accepted line in bytes, the newline excluded but a "\r" before it counted
  /// (>= 1; the daemon's default is 1 MiB).
  explicit LineFramer(std::size_t max_line_bytes);

  /// Consumes n bytes and appends the frames they complete to `out`.
  void feed(const char* data, std::size_t n, std::vector<Frame>& out);

  /// Bytes of an unfinished line currently held (never more than max_line_bytes).
  std::size_t buffered() const { return buffer_.size(); }
  /// True while skipping the rest of an oversize line.
  bool discarding() const { return discarding_; }
  std::size_t max_line_bytes() const { return max_; }

 private:
  void emit(std::string&& line, std::vector<Frame>& out);

  std::size_t max_;
  std::string buffer_;
  bool discarding_ = false;
};

}  // namespace lsp::planner
