// Framing: lines across reads, the size limit, and that an oversize line is never buffered whole.
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "planner/rpc/line_framer.hpp"

using lsp::planner::Frame;
using lsp::planner::LineFramer;

namespace {

std::vector<Frame> feed_all(LineFramer& f, const std::string& bytes) {
  std::vector<Frame> out;
  f.feed(bytes.data(), bytes.size(), out);
  return out;
}

std::vector<std::string> lines_of(const std::vector<Frame>& frames) {
  std::vector<std::string> lines;
  for (const auto& f : frames) lines.push_back(f.oversize ? "<oversize>" : f.line);
  return lines;
}

}  // namespace

TEST_CASE("framer splits lines, strips CR and skips empty lines", "[daemon][framing]") {
  LineFramer f(64);
  CHECK(lines_of(feed_all(f, "a\nbc\r\n\n\r\nd")) == std::vector<std::string>{"a", "bc"});
  CHECK(f.buffered() == 1);
  CHECK(lines_of(feed_all(f, "ef\n")) == std::vector<std::string>{"def"});
  CHECK(f.buffered() == 0);
}

TEST_CASE("framer output does not depend on how the stream is cut into reads", "[daemon][framing]") {
  std::string stream;
  for (int i = 0; i < 200; ++i) stream += std::string(static_cast<std::size_t>(i % 37), 'x') + std::to_string(i) + "\n";
  stream += std::string(100, 'y') + "\n";  // over the limit of 80 below
  stream += "tail\n";
  LineFramer whole(80);
  const auto expected = lines_of(feed_all(whole, stream));
  REQUIRE(expected.size() == 202);
  CHECK(expected[200] == "<oversize>");

  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    LineFramer f(80);
    std::vector<Frame> frames;
    std::size_t pos = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min<std::size_t>(stream.size() - pos, 1 + rng() % 50);
      f.feed(stream.data() + pos, n, frames);
      pos += n;
    }
    CHECK(lines_of(frames) == expected);
  }
}

TEST_CASE("a line of exactly the limit passes, one byte more is refused", "[daemon][framing]") {
  LineFramer f(10);
  CHECK(lines_of(feed_all(f, std::string(10, 'a') + "\n")) == std::vector<std::string>{std::string(10, 'a')});
  CHECK(lines_of(feed_all(f, std::string(11, 'a') + "\nok\n")) == std::vector<std::string>{"<oversize>", "ok"});
}

TEST_CASE("an oversize line is refused as soon as it passes the limit and never buffered", "[daemon][framing]") {
  const std::size_t limit = 1024;
  LineFramer f(limit);
  std::vector<Frame> frames;
  const std::string chunk(300, 'z');
  std::size_t max_buffered = 0;
  for (int i = 0; i < 7000; ++i) {  // ~2 MiB without a newline
    f.feed(chunk.data(), chunk.size(), frames);
    max_buffered = std::max(max_buffered, f.buffered());
  }
  CHECK(max_buffered <= limit);
  REQUIRE(frames.size() == 1);  // one refusal, not one per read
  CHECK(frames[0].oversize);
  CHECK(f.discarding());
  CHECK(f.buffered() == 0);
  frames.clear();
  const std::string rest = "zzz\n{\"next\":1}\n";
  f.feed(rest.data(), rest.size(), frames);
  CHECK(lines_of(frames) == std::vector<std::string>{"{\"next\":1}"});
  CHECK_FALSE(f.discarding());
}

TEST_CASE("framer rejects a zero limit", "[daemon][framing]") {
  REQUIRE_THROWS_WITH(LineFramer(0), Catch::Contains("max_line_bytes"));
}
