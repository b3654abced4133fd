#pragma once
// The model store: one HDF5 file per skill (`<dir>/<skill>.h5`) holding named tensor trains with their
// grids and a JSON metadata blob. Written atomically (temp file + fsync + rename), validated on load.

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/tt/grid.hpp"
#include "common/tt/tensor_train.hpp"

// File layout (schema version 1):
//   /                  attributes format (string), schema_version (int64), skill (string),
//                      metadata (string, a JSON object), metadata_checksum (uint64)
//   /<tensor>/         one group per TT; attribute dims (int64) = d
//   /<tensor>/grid/axis_k   float64 [n_k] node values; attributes name (string), kind ("continuous" |
//                      "categorical"), checksum (uint64)
//   /<tensor>/core_k   float64 [r_{k-1}, n_k, r_k], C order (last index fastest); attribute checksum
//                      (uint64). Element (a, i, b) is row a + r_{k-1} i, column b of TensorTrain::core(k).
// Skill-level facts (dt, gamma, spaces, training config, metrics, skill parameters) go in metadata.
// Checksums are 64-bit FNV-1a: over the bytes of the metadata string, and over the IEEE bit patterns
// (as uint64 words, so independent of byte order) of a dataset's values in C order. Each FNV step is
// a bijection of the state, so any single changed byte or word always changes the checksum.
// Written in the HDF5 1.8 object format, whose superblock and object headers carry their own
// checksums, with fixed-length strings (inside those object headers, not in the unchecksummed global
// heap) and contiguous datasets (their address lives in the checksummed header). HDF5's own
// Fletcher-32 filter is not enough: a corrupted chunk address pointing at zero-filled free space
// passes it (the Fletcher sum of zeros is zero). Objects carry no timestamps, so the same model gives
// the same bytes. Readable by HDF5 >= 1.8.

namespace lsp::store {

/// Value of the root attribute `format`; a file with any other value is not a model store file.
inline constexpr std::string_view format_name = "lsp-model-store";
/// Schema version written by this build; files with a larger version are refused on load.
inline constexpr int schema_version = 1;

/// Every failure of the store (bad caller input, unreadable or invalid file, failed write). The message
/// names the file and what is wrong.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A tensor train together with the grid its indices refer to (grid.sizes() == tt.sizes()).
struct NamedTT {
  lsp::tt::Grid grid;
  lsp::tt::TensorTrain tt;
};

/// Everything stored for one skill.
struct Model {
  /// Skill name: 1–64 characters from [A-Za-z0-9_-], starting with a letter or digit.
  std::string skill;
  /// TT groups by name (e.g. "value", "advantage"): 1–64 characters from [A-Za-z0-9_].
  std::map<std::string, NamedTT> tensors;
  /// Configs, metrics, spaces, parameters. Must be a JSON object; numbers must be finite.
  nlohmann::json metadata = nlohmann::json::object();

  /// The tensor with this name; throws StoreError naming the skill and the tensors it does have.
  const NamedTT& tensor(const std::string& name) const;
};

/// True when name is a valid skill name (see Model::skill).
bool is_valid_skill_name(std::string_view name);
/// True when name is a valid tensor name (see Model::tensors).
bool is_valid_tensor_name(std::string_view name);

/// `<dir>/<skill>.h5`; throws StoreError if skill is not a valid skill name.
std::filesystem::path model_path(const std::filesystem::path& dir, const std::string& skill);

/// Validates the model (names, grid/TT sizes, finite values, metadata), then writes it atomically to
/// file: a temp file `<file>.tmp.<pid>.<random>` in the same directory is written, fsynced and renamed
/// over file, and the directory is fsynced. On any failure the temp file is removed, the old file is
/// left untouched, and StoreError is thrown. The directory must exist. Thread-safe.
void save_model(const std::filesystem::path& file, const Model& model);

/// Reads and fully validates a model file (format, schema version, names, shapes across cores and with
/// the grids, finite values, sizes against the file size before any allocation). Each name in
/// required_tensors must be present. Throws StoreError naming the file and the problem. Thread-safe:
/// the store serialises its HDF5 calls with a process-wide mutex (the serial HDF5 build is not
/// thread-safe, so other code must not call HDF5 concurrently with the store).
Model load_model(const std::filesystem::path& file, const std::vector<std::string>& required_tensors = {});

/// load_model(model_path(dir, skill), required_tensors), also checking that the file's skill is skill.
Model load_skill(const std::filesystem::path& dir, const std::string& skill,
                 const std::vector<std::string>& required_tensors = {});

/// Removes the temp files `<skill>.h5.tmp.<pid>.<hex>` in dir that no writer can still be using: their
/// pid is not running, or the process that now has that pid started after the file was last written
/// (the pid was reused). A writer killed by a signal that cannot be caught (SIGKILL, power loss)
/// leaves its temp file behind; call this when opening a store for writing. Files of live writers and
/// every other file are left alone. Returns the removed paths. Throws StoreError if dir is not a
/// directory.
std::vector<std::filesystem::path> remove_stale_temp_files(const std::filesystem::path& dir);

/// Sorted skill names of the regular files `<skill>.h5` in dir with a valid skill name (temp files and
/// other names are skipped; contents are not opened). Throws StoreError if dir is not a directory.
std::vector<std::string> list_models(const std::filesystem::path& dir);

}  // namespace lsp::store
