#include "trainer/bench/batch/results_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/report/bench_report.hpp"

namespace lsp::trainer::batch {
namespace {

std::string join_header(const std::vector<std::string>& cols) {
  std::string s;
  for (const auto& c : cols) s += (s.empty() ? "" : ",") + c;
  return s;
}

[[noreturn]] void io_error(const std::filesystem::path& f, const std::string& what) {
  throw std::runtime_error("results file '" + f.string() + "': " + what + ": " + std::strerror(errno));
}

}  // namespace

ResultsFile::ResultsFile(const std::filesystem::path& file, std::vector<std::string> columns) : file_(file), columns_(std::move(columns)) {
  if (columns_.empty() || columns_.front() != "id") throw std::invalid_argument("ResultsFile: the first column must be 'id'");
  std::error_code ec;
  std::string text;
  if (std::filesystem::exists(file_, ec)) {
    std::ifstream in(file_, std::ios::binary);
    if (!in) io_error(file_, "cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  // A row is complete only with its newline; a torn tail is cut off so that the next append starts
  // clean. A file that is only the start of this batch's header holds nothing (this code never
  // leaves one, see create_with_header; an older writer could be killed between creating and
  // writing it); anything else without a complete line is not ours to overwrite.
  const std::size_t end = text.rfind('\n');
  if (end == std::string::npos) {
    if (report::csv_line(columns_).rfind(text, 0) != 0)
      throw std::runtime_error("results file '" + file_.string() + "': not a results file (no complete header line); use another results folder");
    create_with_header();
    return;
  }
  const std::size_t keep = end + 1;
  if (keep != text.size()) {
    spdlog::warn("results file '{}': dropping an incomplete last line ({} bytes; the writer was interrupted)", file_.string(), text.size() - keep);
    std::filesystem::resize_file(file_, keep, ec);
    if (ec) throw std::runtime_error("results file '" + file_.string() + "': cannot cut the incomplete last line: " + ec.message());
    text.resize(keep);
  }
  const report::Table t = report::parse_csv(text, file_.string());
  if (t.columns != columns_)
    throw std::runtime_error("results file '" + file_.string() + "': its columns (" + join_header(t.columns) + ") are not this batch's (" +
                             join_header(columns_) + "); use another results folder");
  for (const auto& cells : t.rows) {
    Row r;
    for (std::size_t c = 0; c < columns_.size(); ++c) r[columns_[c]] = cells[c];
    if (index_.count(r["id"])) continue;  // a job recorded twice keeps its first row
    index_[r["id"]] = rows_.size();
    rows_.push_back(std::move(r));
  }
}

void ResultsFile::create_with_header() const {
  // The header is written to a file of its own and moved into place whole: whenever the runner is
  // killed, the results file is either absent or starts with its complete header.
  const std::string header = report::csv_line(columns_);
  const std::filesystem::path tmp = file_.string() + ".new." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) io_error(tmp, "cannot create");
  if (::write(fd, header.data(), header.size()) != static_cast<ssize_t>(header.size()) || ::fsync(fd) != 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
    io_error(tmp, "cannot write the header");
  }
  ::close(fd);
  if (::rename(tmp.c_str(), file_.c_str()) != 0) {
    ::unlink(tmp.c_str());
    io_error(file_, "cannot move the header file into place");
  }
}

const Row* ResultsFile::find(const std::string& id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? nullptr : &rows_[it->second];
}

void ResultsFile::append(const Row& row) {
  for (const auto& [k, v] : row) {
    (void)v;
    bool known = false;
    for (const auto& c : columns_) known = known || c == k;
    if (!known) throw std::invalid_argument("results file '" + file_.string() + "': unknown column '" + k + "'");
  }
  const auto id = row.find("id");
  if (id == row.end() || id->second.empty()) throw std::invalid_argument("results file '" + file_.string() + "': a row without an id");
  if (index_.count(id->second)) throw std::invalid_argument("results file '" + file_.string() + "': job '" + id->second + "' is already recorded");
  std::vector<std::string> cells;
  for (const auto& c : columns_) {
    const auto it = row.find(c);
    cells.push_back(it == row.end() ? "" : it->second);
  }
  const std::string line = report::csv_line(cells);
  // One write of the whole line with O_APPEND: a concurrent reader or a kill sees all of it or a torn
  // tail without newline, which the next open drops.
  const int fd = ::open(file_.c_str(), O_WRONLY | O_APPEND);
  if (fd < 0) io_error(file_, "cannot open for appending");
  const ssize_t n = ::write(fd, line.data(), line.size());
  const bool ok = n == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) io_error(file_, "cannot append the row of job '" + id->second + "'");
  Row full;
  for (std::size_t c = 0; c < columns_.size(); ++c) full[columns_[c]] = cells[c];
  index_[id->second] = rows_.size();
  rows_.push_back(std::move(full));
}

}  // namespace lsp::trainer::batch
