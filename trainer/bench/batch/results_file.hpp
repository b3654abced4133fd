#pragma once
// ResultsFile: the append-only CSV of a batch, one row per finished job, written the moment the job
// ends (one write and an fsync per row), so that an interrupted batch loses at most its jobs in flight
// and the same command continues it. A torn last line (the writer killed mid-row) is dropped on open.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace lsp::trainer::batch {

/// One row: column name -> cell.
using Row = std::map<std::string, std::string>;

class ResultsFile {
 public:
  /// Opens (or creates, with the header line) `file`. `columns` must start with "id". Throws
  /// std::runtime_error naming the file when it cannot be read or written, or when its header is not
  /// `columns` (a batch file of another kind or version: choose another results folder).
  ResultsFile(const std::filesystem::path& file, std::vector<std::string> columns);

  const std::filesystem::path& path() const { return file_; }
  const std::vector<std::string>& columns() const { return columns_; }
  /// Finished rows in file order.
  const std::vector<Row>& rows() const { return rows_; }
  /// The row of job `id`, or nullptr.
  const Row* find(const std::string& id) const;
  /// Appends and syncs the row (missing columns are written empty; unknown columns are an error).
  /// Throws std::invalid_argument on an unknown column or a duplicate id, std::runtime_error on I/O.
  void append(const Row& row);

 private:
  // Writes a file holding just the header, in place of whatever file_ holds.
  void create_with_header() const;
  std::filesystem::path file_;
  std::vector<std::string> columns_;
  std::vector<Row> rows_;
  std::map<std::string, std::size_t> index_;
};

}  // namespace lsp::trainer::batch
