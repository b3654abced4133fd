#pragma once
// A fresh temporary directory for a test (mkdtemp: unique even across parallel test processes),
// removed with everything in it when the object goes out of scope.

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace lsp::test {

class TempDir {
 public:
  explicit TempDir(const std::string& tag = "tmp") {
    std::string tmpl = (std::filesystem::temp_directory_path() / ("lsp-test-" + tag + "-XXXXXX")).string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed for " + tmpl);
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace lsp::test
