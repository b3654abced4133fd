#include "common/store/model_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cctype>
#include <cstring>
#include <fstream>
#include <optional>
#include <system_error>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>

#include <H5Cpp.h>
#include <spdlog/spdlog.h>

// The file layout is described in model_store.hpp.

namespace lsp::store {
namespace {

namespace fs = std::filesystem;
using Eigen::Index;
using Eigen::MatrixXd;
using nlohmann::json;

// Limits that keep a corrupt or hostile file from making the loader allocate or loop absurdly.
constexpr long long max_dims = 4096;         // dimensions per TT
constexpr hsize_t max_tensors = 1024;        // TT groups per file
constexpr long double max_elements = 1 << 28;  // float64 values per dataset (2 GiB)
constexpr std::size_t max_name_length = 64;

constexpr const char* kind_continuous = "continuous";
constexpr const char* kind_categorical = "categorical";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::string shape_string(const std::vector<hsize_t>& dims) {
  std::ostringstream s;
  s << "(";
  for (std::size_t i = 0; i < dims.size(); ++i) s << (i ? ", " : "") << dims[i];
  s << (dims.size() == 1 ? ",)" : ")");
  return s.str();
}

// Multi-index [i0, i1, ...] of a flat C-order offset, for error messages.
std::string index_string(hsize_t flat, const std::vector<hsize_t>& dims) {
  std::vector<hsize_t> idx(dims.size());
  for (std::size_t k = dims.size(); k-- > 0;) {
    idx[k] = flat % dims[k];
    flat /= dims[k];
  }
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < idx.size(); ++i) s << (i ? ", " : "") << idx[i];
  s << "]";
  return s.str();
}

std::string number_string(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The serial HDF5 build keeps global state without locks, so every HDF5 call in the process made by
// the store goes through this mutex.
class Hdf5Lock {
 public:
  Hdf5Lock() : lock_(mutex()) {
    static bool quiet = false;
    if (!quiet) {
      // Errors become exceptions turned into StoreError messages; HDF5 must not print its own stack
      // traces to stderr. (Its error stack is not walked for details either: in HDF5 1.10.8 walking
      // the stack of a metadata checksum failure leaks internal state, and the library then reports
      // "infinite loop closing library" at exit.)
      H5::Exception::dontPrint();
      quiet = true;
    }
  }
  Hdf5Lock(const Hdf5Lock&) = delete;
  Hdf5Lock& operator=(const Hdf5Lock&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
};

// The failing HDF5 call, e.g. "H5Fopen failed".
std::string hdf5_detail(const H5::Exception& e) { return e.getDetailMsg(); }

bool valid_name(std::string_view name, bool allow_dash) {
  if (name.empty() || name.size() > max_name_length) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (alnum) continue;
    if (i == 0 && allow_dash) return false;  // skill names start with a letter or digit
    if (c == '_' || (allow_dash && c == '-')) continue;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------
// Validation before writing.

void check_json_finite(const json& j, const std::string& where, const std::string& prefix) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw StoreError(prefix + "metadata value at '" + (where.empty() ? "/" : where) + "' is " +
                     number_string(j.get<double>()) + ": JSON has no non-finite numbers");
  if (j.is_object())
    for (const auto& item : j.items()) check_json_finite(item.value(), where + "/" + item.key(), prefix);
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) check_json_finite(j[i], where + "/" + std::to_string(i), prefix);
}

// Throws StoreError(prefix + problem) unless the model can be written and read back; returns the
// serialised metadata.
std::string validate_for_save(const Model& model, const std::string& prefix) {
  if (!is_valid_skill_name(model.skill))
    throw StoreError(prefix + "skill name '" + model.skill +
                     "' is invalid: need 1-64 characters from [A-Za-z0-9_-], starting with a letter or digit");
  if (!model.metadata.is_object())
    throw StoreError(prefix + "metadata must be a JSON object, got " + model.metadata.type_name());
  check_json_finite(model.metadata, "", prefix);
  std::string text;
  try {
    text = model.metadata.dump();
  } catch (const json::exception& e) {
    throw StoreError(prefix + "metadata cannot be serialised: " + e.what());
  }
  if (model.tensors.size() > max_tensors)
    throw StoreError(prefix + std::to_string(model.tensors.size()) + " tensors, at most " + std::to_string(max_tensors));
  for (const auto& [name, named] : model.tensors) {
    const std::string where = "tensor '" + name + "'";
    if (!is_valid_tensor_name(name))
      throw StoreError(prefix + "tensor name '" + name + "' is invalid: need 1-64 characters from [A-Za-z0-9_]");
    const lsp::tt::TensorTrain& t = named.tt;
    const lsp::tt::Grid& g = named.grid;
    if (t.dims() < 1) throw StoreError(prefix + where + " has no dimensions (an empty TensorTrain)");
    if (t.dims() > max_dims)
      throw StoreError(prefix + where + " has " + std::to_string(t.dims()) + " dimensions, at most " + std::to_string(max_dims));
    if (g.dims() != t.dims())
      throw StoreError(prefix + where + ": grid has " + std::to_string(g.dims()) + " dimensions but the TT has " + std::to_string(t.dims()));
    for (int k = 0; k < t.dims(); ++k) {
      if (g.axis(k).name().find('\0') != std::string::npos)
        throw StoreError(prefix + where + ": grid axis " + std::to_string(k) + " name contains a NUL character");
      if (g.axis(k).size() != t.size(k))
        throw StoreError(prefix + where + ": grid axis " + std::to_string(k) + " ('" + g.axis(k).name() + "') has " +
                         std::to_string(g.axis(k).size()) + " nodes but the TT has size " + std::to_string(t.size(k)));
      const MatrixXd& c = t.core(k);
      if (static_cast<long double>(c.size()) > max_elements)
        throw StoreError(prefix + where + " core " + std::to_string(k) + " has " + std::to_string(c.size()) +
                         " values, more than the per-dataset limit of 2^28");
      const Index r0 = t.rank(k);
      for (Index col = 0; col < c.cols(); ++col)
        for (Index row = 0; row < c.rows(); ++row)
          if (!std::isfinite(c(row, col)))
            throw StoreError(prefix + where + " core " + std::to_string(k) + " has a non-finite value (" +
                             number_string(c(row, col)) + ") at [" + std::to_string(row % r0) + ", " +
                             std::to_string(row / r0) + ", " + std::to_string(col) + "]");
    }
  }
  return text;
}

// ---------------------------------------------------------------------------------------------------
// Writing (HDF5 lock held).

void write_string_attr(H5::H5Object& obj, const char* name, const std::string& value) {
  // HDF5 has no zero-length fixed strings: "" is stored as one NUL (read back as "").
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(1, value.size()));
  type.setStrpad(H5T_STR_NULLPAD);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

void write_int_attr(H5::H5Object& obj, const char* name, long long value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_LLONG, &value);
}

std::uint64_t fnv1a_bytes(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

std::uint64_t fnv1a_words(const double* values, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, values + i, sizeof bits);
    h = (h ^ bits) * 0x100000001b3ULL;
  }
  return h;
}

void write_u64_attr(H5::H5Object& obj, const char* name, std::uint64_t value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::STD_U64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_UINT64, &value);
}

// Objects are created without modification times (HDF5 stores them by default), so the same model
// always gives a byte-identical file.
H5::Group create_group(const H5::Group& parent, const std::string& name) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  if (gcpl < 0) throw H5::GroupIException("create_group", "H5Pcreate failed");
  H5Pset_obj_track_times(gcpl, false);
  const hid_t id = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) throw H5::GroupIException("create_group", "H5Gcreate2 failed for '" + name + "'");
  H5::Group g(id);  // takes its own reference
  H5Gclose(id);
  return g;
}

H5::DataSet write_doubles(H5::Group& g, const std::string& name, const std::vector<hsize_t>& dims, const double* data) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList plist;
  H5Pset_obj_track_times(plist.getId(), false);
  H5::DataSet ds = g.createDataSet(name, H5::PredType::IEEE_F64LE, space, plist);
  ds.write(data, H5::PredType::NATIVE_DOUBLE);
  hsize_t count = 1;
  for (hsize_t n : dims) count *= n;
  write_u64_attr(ds, "checksum", fnv1a_words(data, static_cast<std::size_t>(count)));
  return ds;
}

void write_model(H5::H5File& f, const Model& model, const std::string& metadata_text) {
  write_string_attr(f, "format", std::string(format_name));
  write_int_attr(f, "schema_version", schema_version);
  write_string_attr(f, "skill", model.skill);
  write_string_attr(f, "metadata", metadata_text);
  write_u64_attr(f, "metadata_checksum", fnv1a_bytes(metadata_text));
  std::vector<double> buf;
  for (const auto& [name, named] : model.tensors) {
    const lsp::tt::TensorTrain& t = named.tt;
    H5::Group g = create_group(f, name);
    write_int_attr(g, "dims", t.dims());
    H5::Group grid = create_group(g, "grid");
    for (int k = 0; k < t.dims(); ++k) {
      const lsp::tt::Axis& axis = named.grid.axis(k);
      H5::DataSet ds = write_doubles(grid, "axis_" + std::to_string(k), {static_cast<hsize_t>(axis.size())}, axis.nodes().data());
      write_string_attr(ds, "name", axis.name());
      write_string_attr(ds, "kind", axis.is_categorical() ? kind_categorical : kind_continuous);
    }
    for (int k = 0; k < t.dims(); ++k) {
      // Left unfolding row a + r0 i, column b  ->  C-order element (a, i, b).
      const MatrixXd& c = t.core(k);
      const Index r0 = t.rank(k), n = t.size(k), r1 = t.rank(k + 1);
      buf.resize(static_cast<std::size_t>(c.size()));
      for (Index a = 0; a < r0; ++a)
        for (Index i = 0; i < n; ++i)
          for (Index b = 0; b < r1; ++b) buf[static_cast<std::size_t>((a * n + i) * r1 + b)] = c(a + r0 * i, b);
      write_doubles(g, "core_" + std::to_string(k),
                    {static_cast<hsize_t>(r0), static_cast<hsize_t>(n), static_cast<hsize_t>(r1)}, buf.data());
    }
  }
}

// strerror is not thread-safe; the generic error category is.
std::string errno_message(int err) { return std::error_code(err, std::generic_category()).message(); }

// Removes the temp file unless the write was committed by the rename.
struct TempFile {
  fs::path path;
  bool armed = true;
  TempFile() = default;
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!armed) return;
    std::error_code ec;
    fs::remove(path, ec);
  }
};

// `<file>.tmp.<pid>.<random>` created with O_EXCL, so concurrent writers (threads or processes) never
// share a temp file. The random part only has to be unique, not reproducible, so its engine is
// seeded from std::random_device rather than a fixed seed.
void create_temp(TempFile& tmp, const fs::path& dir, const fs::path& file, const std::string& prefix) {
  static std::atomic<std::uint64_t> counter{0};
  static thread_local std::mt19937_64 rng{(static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}()};
  for (int attempt = 0;; ++attempt) {
    std::ostringstream name;
    name << file.filename().string() << ".tmp." << ::getpid() << "." << std::hex << (rng() ^ counter.fetch_add(1));
    const fs::path path = dir / name.str();
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      tmp.path = path;
      return;
    }
    const int err = errno;
    if (err != EEXIST || attempt >= 8)
      throw StoreError(prefix + "cannot create a temporary file in directory " + quoted(dir) + ": " + errno_message(err));
  }
}

// Returns 0 or the errno of the failed open/fsync.
int fsync_path(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  const int rc = ::fsync(fd);
  const int err = rc == 0 ? 0 : errno;
  ::close(fd);
  return err;
}

// ---------------------------------------------------------------------------------------------------
// Reading (HDF5 lock held).

class Reader {
 public:
  Reader(fs::path file, std::uintmax_t file_bytes) : file_(std::move(file)), file_bytes_(file_bytes) {}

  [[noreturn]] void fail(const std::string& what) const { throw StoreError("model file " + quoted(file_) + ": " + what); }

  H5::Attribute attribute(const H5::H5Object& obj, const std::string& where, const char* name, H5T_class_t cls,
                          const char* cls_name) const {
    if (!obj.attrExists(name)) fail(where + " has no attribute '" + name + "'");
    H5::Attribute a = obj.openAttribute(name);
    if (a.getTypeClass() != cls) fail(where + " attribute '" + name + "' is not " + cls_name);
    if (a.getSpace().getSimpleExtentType() != H5S_SCALAR) fail(where + " attribute '" + name + "' is not a scalar");
    return a;
  }

  std::string string_attr(const H5::H5Object& obj, const std::string& where, const char* name) const {
    H5::Attribute a = attribute(obj, where, name, H5T_STRING, "a string");
    const H5::StrType type = a.getStrType();
    // A fixed-length string is allocated at its declared size: bound it by the file before reading.
    if (!type.isVariableStr() && type.getSize() > file_bytes_)
      fail(where + " attribute '" + name + "' claims a string of " + std::to_string(type.getSize()) + " bytes, more than the file holds");
    std::string s;
    a.read(type, s);
    return s;
  }

  long long int_attr(const H5::H5Object& obj, const std::string& where, const char* name) const {
    H5::Attribute a = attribute(obj, where, name, H5T_INTEGER, "an integer");
    long long v = 0;
    a.read(H5::PredType::NATIVE_LLONG, &v);
    return v;
  }

  std::uint64_t u64_attr(const H5::H5Object& obj, const std::string& where, const char* name) const {
    H5::Attribute a = attribute(obj, where, name, H5T_INTEGER, "an integer");
    std::uint64_t v = 0;
    a.read(H5::PredType::NATIVE_UINT64, &v);
    return v;
  }

  // Child of g that must exist and be of the given type.
  void expect_child(const H5::Group& g, const std::string& where, const std::string& name, H5O_type_t type) const {
    const char* what = type == H5O_TYPE_GROUP ? "group" : "dataset";
    if (!g.nameExists(name)) fail(where + " has no " + what + " '" + name + "'");
    if (g.childObjType(name) != type) fail(where + " member '" + name + "' is not a " + what);
  }

  // Shape of a float64 dataset of the given rank.
  std::vector<hsize_t> shape(const H5::DataSet& ds, const std::string& where, int rank) const {
    if (ds.getTypeClass() != H5T_FLOAT) fail(where + " is not a floating-point dataset");
    const std::size_t bytes = ds.getFloatType().getSize();
    if (bytes != 8) fail(where + " holds " + std::to_string(bytes) + "-byte floats, expected float64");
    const H5::DataSpace space = ds.getSpace();
    if (space.getSimpleExtentType() != H5S_SIMPLE) fail(where + " is not a simple array");
    const int nd = space.getSimpleExtentNdims();
    if (nd != rank) fail(where + " has " + std::to_string(nd) + " dimensions, expected " + std::to_string(rank));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    space.getSimpleExtentDims(dims.data());
    for (hsize_t n : dims)
      if (n == 0) fail(where + " has shape " + shape_string(dims) + " with an empty dimension");
    return dims;
  }

  // Reads a dataset of the given shape after checking its size against what the file can hold (so a
  // corrupt header cannot make us allocate), and checks that every value is finite.
  std::vector<double> doubles(const H5::DataSet& ds, const std::string& where, const std::vector<hsize_t>& dims) {
    long double count = 1;  // long double: the product of corrupt extents may overflow 64 bits
    for (hsize_t n : dims) count *= static_cast<long double>(n);
    const long double bytes = 8 * count;
    if (bytes > static_cast<long double>(file_bytes_ - used_bytes_)) {
      std::ostringstream s;
      s << where << " claims shape " << shape_string(dims) << " = " << count << " float64 values (" << bytes
        << " bytes), more than the file's " << file_bytes_ << " bytes can hold: corrupt header";
      fail(s.str());
    }
    if (count > max_elements) {
      std::ostringstream s;
      s << where << " claims shape " << shape_string(dims) << " = " << count << " values, more than the per-dataset limit of 2^28";
      fail(s.str());
    }
    const hsize_t n = static_cast<hsize_t>(count);
    const hsize_t stored = ds.getStorageSize();
    if (stored < 8 * n)
      fail(where + " stores only " + std::to_string(stored) + " of its " + std::to_string(8 * n) + " bytes: truncated or unwritten");
    used_bytes_ += 8 * n;
    std::vector<double> v(static_cast<std::size_t>(n));
    const std::uint64_t expected = u64_attr(ds, where, "checksum");
    try {
      ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    } catch (const H5::Exception& e) {
      fail(where + " data cannot be read: " + hdf5_detail(e));
    }
    for (hsize_t i = 0; i < n; ++i)
      if (!std::isfinite(v[i]))
        fail(where + " has a non-finite value (" + number_string(v[i]) + ") at " + index_string(i, dims));
    if (fnv1a_words(v.data(), v.size()) != expected) fail(where + " data does not match its checksum: corrupt");
    return v;
  }

 private:
  fs::path file_;
  std::uintmax_t file_bytes_;
  std::uintmax_t used_bytes_ = 0;
};

lsp::tt::Axis read_axis(Reader& r, const H5::Group& grid, const std::string& where, int k) {
  const std::string name = "axis_" + std::to_string(k);
  const std::string aw = where + " grid axis " + std::to_string(k);
  r.expect_child(grid, where + " grid", name, H5O_TYPE_DATASET);
  const H5::DataSet ds = grid.openDataSet(name);
  const std::string axis_name = r.string_attr(ds, aw, "name");
  const std::string kind = r.string_attr(ds, aw, "kind");
  const std::vector<hsize_t> dims = r.shape(ds, aw, 1);
  if (kind != kind_continuous && kind != kind_categorical)
    r.fail(aw + " has kind '" + kind + "', expected 'continuous' or 'categorical'");
  std::vector<double> nodes = r.doubles(ds, aw, dims);
  if (kind == kind_categorical) {
    try {
      return lsp::tt::Axis::categorical(axis_name, std::move(nodes));
    } catch (const std::invalid_argument& e) {
      r.fail(aw + ": " + e.what());
    }
  }
  const int n = static_cast<int>(nodes.size());
  if (n < 2) r.fail(aw + " is continuous with " + std::to_string(n) + " node, need at least 2");
  for (int i = 1; i < n; ++i)
    if (!(nodes[i] > nodes[i - 1])) r.fail(aw + " nodes are not strictly increasing at index " + std::to_string(i));
  // Our own uniform axes reproduce lo + (hi - lo) t bit for bit; nodes from other tools that are
  // uniform up to a few ulps (numpy.linspace) are snapped to them, anything else is a graded axis.
  const lsp::tt::Axis uniform = lsp::tt::Axis::continuous(axis_name, nodes.front(), nodes.back(), n);
  const double tol = 8 * std::numeric_limits<double>::epsilon() * std::max(std::abs(nodes.front()), std::abs(nodes.back()));
  bool is_uniform = true;
  for (int i = 0; i < n; ++i) is_uniform = is_uniform && std::abs(uniform.node(i) - nodes[i]) <= tol;
  if (is_uniform) return uniform;
  try {
    return lsp::tt::Axis::continuous_nodes(axis_name, std::move(nodes));
  } catch (const std::invalid_argument& e) {
    r.fail(aw + ": " + e.what());
  }
}

NamedTT read_tensor(Reader& r, const H5::Group& g, const std::string& name) {
  const std::string where = "tensor '" + name + "'";
  const long long d = r.int_attr(g, where, "dims");
  if (d < 1 || d > max_dims)
    r.fail(where + " has dims = " + std::to_string(d) + ", expected 1.." + std::to_string(max_dims));
  r.expect_child(g, where, "grid", H5O_TYPE_GROUP);
  for (long long k = 0; k < d; ++k) r.expect_child(g, where, "core_" + std::to_string(k), H5O_TYPE_DATASET);
  const hsize_t members = g.getNumObjs();
  if (members != static_cast<hsize_t>(d + 1))
    r.fail(where + " has " + std::to_string(members) + " members, expected exactly 'grid' and core_0..core_" + std::to_string(d - 1));

  const H5::Group grid_group = g.openGroup("grid");
  const hsize_t axes_count = grid_group.getNumObjs();
  if (axes_count != static_cast<hsize_t>(d))
    r.fail(where + " grid has " + std::to_string(axes_count) + " members, expected exactly axis_0..axis_" + std::to_string(d - 1));
  std::vector<lsp::tt::Axis> axes;
  for (int k = 0; k < d; ++k) axes.push_back(read_axis(r, grid_group, where, k));
  lsp::tt::Grid grid(std::move(axes));

  // All shapes first: a broken rank chain is reported as such, and no core is read before the whole
  // chain is known to be consistent.
  std::vector<H5::DataSet> sets;
  std::vector<std::vector<hsize_t>> shapes;
  hsize_t r_prev = 1;
  for (int k = 0; k < d; ++k) {
    const std::string cw = where + " core_" + std::to_string(k);
    sets.push_back(g.openDataSet("core_" + std::to_string(k)));
    std::vector<hsize_t> dims = r.shape(sets.back(), cw, 3);
    if (dims[0] != r_prev)
      r.fail(cw + " has shape " + shape_string(dims) + " but its left rank must be " + std::to_string(r_prev) +
             (k == 0 ? " (r_0 = 1)" : " (the right rank of core_" + std::to_string(k - 1) + ")") + ": inconsistent core shapes");
    if (dims[1] != static_cast<hsize_t>(grid.axis(k).size()))
      r.fail(cw + " has shape " + shape_string(dims) + " but grid axis " + std::to_string(k) + " ('" + grid.axis(k).name() +
             "') has " + std::to_string(grid.axis(k).size()) + " nodes: grid/core size mismatch");
    r_prev = dims[2];
    shapes.push_back(std::move(dims));
  }
  if (r_prev != 1)
    r.fail(where + " core_" + std::to_string(d - 1) + " has right rank " + std::to_string(r_prev) + ", must be 1 (r_d = 1): inconsistent core shapes");

  std::vector<MatrixXd> cores;
  for (int k = 0; k < d; ++k) {
    const std::vector<hsize_t>& dims = shapes[static_cast<std::size_t>(k)];
    const std::vector<double> buf = r.doubles(sets[static_cast<std::size_t>(k)], where + " core_" + std::to_string(k), dims);
    const Index r0 = static_cast<Index>(dims[0]), n = static_cast<Index>(dims[1]), r1 = static_cast<Index>(dims[2]);
    MatrixXd c(r0 * n, r1);
    for (Index a = 0; a < r0; ++a)
      for (Index i = 0; i < n; ++i)
        for (Index b = 0; b < r1; ++b) c(a + r0 * i, b) = buf[static_cast<std::size_t>((a * n + i) * r1 + b)];
    cores.push_back(std::move(c));
  }
  const std::vector<int> sizes = grid.sizes();
  try {
    return NamedTT{std::move(grid), lsp::tt::TensorTrain(std::move(cores), sizes)};
  } catch (const std::invalid_argument& e) {
    r.fail(where + ": " + e.what());
  }
}

// Root attributes: format, version, skill, metadata.
void read_root(Reader& r, const H5::H5File& f, Model& m) {
  if (!f.attrExists("format")) r.fail("has no 'format' attribute: not an LSP model store file");
  const std::string format = r.string_attr(f, "root", "format");
  if (format != format_name)
    r.fail("has format '" + format + "', expected '" + std::string(format_name) + "': not an LSP model store file");
  const long long version = r.int_attr(f, "root", "schema_version");
  if (version > schema_version)
    r.fail("has schema version " + std::to_string(version) + ", newer than this build reads (" + std::to_string(schema_version) +
           "): update LSP or retrain");
  if (version < 1) r.fail("has schema version " + std::to_string(version) + ", expected 1.." + std::to_string(schema_version));
  m.skill = r.string_attr(f, "root", "skill");
  if (!is_valid_skill_name(m.skill)) r.fail("skill name '" + m.skill + "' is invalid");
  const std::string text = r.string_attr(f, "root", "metadata");
  if (fnv1a_bytes(text) != r.u64_attr(f, "root", "metadata_checksum")) r.fail("metadata does not match its checksum: corrupt");
  try {
    m.metadata = json::parse(text);
  } catch (const json::exception& e) {
    r.fail(std::string("metadata is not valid JSON: ") + e.what());
  }
  if (!m.metadata.is_object()) r.fail(std::string("metadata is a JSON ") + m.metadata.type_name() + ", expected an object");
}

Model read_model(Reader& r, const H5::H5File& f) {
  Model m;
  try {
    read_root(r, f, m);
  } catch (const H5::Exception& e) {
    r.fail("root group is corrupt: " + hdf5_detail(e));
  }
  const hsize_t count = f.getNumObjs();
  if (count > max_tensors) r.fail("has " + std::to_string(count) + " root members, at most " + std::to_string(max_tensors));
  for (hsize_t i = 0; i < count; ++i) {
    const std::string name = f.getObjnameByIdx(i);
    if (!is_valid_tensor_name(name)) r.fail("root member name '" + name + "' is not a valid tensor name");
    try {
      if (f.childObjType(name) != H5O_TYPE_GROUP) r.fail("root member '" + name + "' is not a tensor group");
      m.tensors.emplace(name, read_tensor(r, f.openGroup(name), name));
    } catch (const H5::Exception& e) {
      r.fail("tensor '" + name + "' is corrupt: " + hdf5_detail(e));
    }
  }
  return m;
}

std::string tensor_names(const Model& m) {
  std::string s;
  for (const auto& [name, t] : m.tensors) s += (s.empty() ? "" : ", ") + name;
  return s.empty() ? "none" : s;
}

}  // namespace

const NamedTT& Model::tensor(const std::string& name) const {
  const auto it = tensors.find(name);
  if (it == tensors.end()) throw StoreError("model '" + skill + "' has no tensor '" + name + "' (it has: " + tensor_names(*this) + ")");
  return it->second;
}

bool is_valid_skill_name(std::string_view name) { return valid_name(name, true); }
bool is_valid_tensor_name(std::string_view name) { return valid_name(name, false); }

fs::path model_path(const fs::path& dir, const std::string& skill) {
  if (!is_valid_skill_name(skill))
    throw StoreError("skill name '" + skill + "' is invalid: need 1-64 characters from [A-Za-z0-9_-], starting with a letter or digit");
  return dir / (skill + ".h5");
}

void save_model(const fs::path& file, const Model& model) {
  const std::string prefix = "cannot save model '" + model.skill + "' to " + quoted(file) + ": ";
  const std::string metadata_text = validate_for_save(model, prefix);
  if (file.filename().empty() || file.filename() == "." || file.filename() == "..")
    throw StoreError(prefix + "the path has no file name");
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) throw StoreError(prefix + "directory " + quoted(dir) + " does not exist");
  if (!fs::is_directory(st)) throw StoreError(prefix + quoted(dir) + " is not a directory");

  TempFile tmp;
  create_temp(tmp, dir, file, prefix);
  {
    const Hdf5Lock lock;
    try {
      H5::FileAccPropList fapl;
      fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_V18);
      H5::FileCreatPropList fcpl;
      H5Pset_obj_track_times(fcpl.getId(), false);  // for the root group
      H5::H5File f(tmp.path.string(), H5F_ACC_TRUNC, fcpl, fapl);
      write_model(f, model, metadata_text);
      f.close();
    } catch (const H5::Exception& e) {
      throw StoreError(prefix + "writing the temporary file " + quoted(tmp.path) + " failed: " + hdf5_detail(e));
    }
  }
  if (const int err = fsync_path(tmp.path, O_RDONLY))
    throw StoreError(prefix + "cannot flush " + quoted(tmp.path) + " to disk: " + errno_message(err));
  if (::rename(tmp.path.c_str(), file.c_str()) != 0) {
    const int err = errno;
    throw StoreError(prefix + "cannot rename the temporary file over it: " + errno_message(err));
  }
  tmp.armed = false;
  // The new file is in place; only its durability across a power loss depends on the directory sync.
  if (const int err = fsync_path(dir, O_RDONLY | O_DIRECTORY))
    spdlog::warn("model store: cannot fsync directory {}: {}", quoted(dir), errno_message(err));
  spdlog::debug("model store: saved skill '{}' ({} tensors) to {}", model.skill, model.tensors.size(), quoted(file));
}

Model load_model(const fs::path& file, const std::vector<std::string>& required_tensors) {
  const auto fail = [&](const std::string& what) -> void { throw StoreError("model file " + quoted(file) + ": " + what); };
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (!fs::exists(st)) fail("does not exist");
  if (!fs::is_regular_file(st)) fail("is not a regular file");
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (ec) fail("cannot read its size: " + ec.message());
  if (bytes == 0) fail("is empty (0 bytes): truncated or never written");

  Model m;
  {
    const Hdf5Lock lock;
    try {
      const htri_t is_hdf5 = H5Fis_hdf5(file.c_str());
      if (is_hdf5 < 0) fail("cannot be read (permission denied or I/O error)");
      if (is_hdf5 == 0)
        fail("is not an HDF5 file: no HDF5 signature in its " + std::to_string(bytes) + " bytes (truncated, or another format)");
      H5::H5File f;
      try {
        f.openFile(file.string(), H5F_ACC_RDONLY);
      } catch (const H5::Exception& e) {
        fail("is truncated or corrupt: HDF5 cannot open it: " + hdf5_detail(e));
      }
      Reader r(file, bytes);
      m = read_model(r, f);
    } catch (const H5::Exception& e) {
      fail("is corrupt: " + hdf5_detail(e));
    }
  }
  for (const std::string& name : required_tensors)
    if (m.tensors.count(name) == 0) fail("has no tensor group '" + name + "' (it has: " + tensor_names(m) + ")");
  spdlog::debug("model store: loaded skill '{}' ({} tensors) from {}", m.skill, m.tensors.size(), quoted(file));
  return m;
}

Model load_skill(const fs::path& dir, const std::string& skill, const std::vector<std::string>& required_tensors) {
  const fs::path file = model_path(dir, skill);
  Model m = load_model(file, required_tensors);
  if (m.skill != skill) throw StoreError("model file " + quoted(file) + " holds skill '" + m.skill + "', expected '" + skill + "'");
  return m;
}

namespace {

// The pid of a store temp file name `<skill>.h5.tmp.<pid>.<hex>`, or -1 for any other name.
long temp_file_pid(const std::string& name) {
  const std::string marker = ".h5.tmp.";
  const std::size_t at = name.find(marker);
  if (at == std::string::npos || !is_valid_skill_name(name.substr(0, at))) return -1;
  const std::string rest = name.substr(at + marker.size());
  const std::size_t dot = rest.find('.');
  if (dot == std::string::npos || dot == 0 || dot > 9 || dot + 1 >= rest.size()) return -1;
  long pid = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    if (rest[i] < '0' || rest[i] > '9') return -1;
    pid = pid * 10 + (rest[i] - '0');
  }
  for (std::size_t i = dot + 1; i < rest.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(rest[i]))) return -1;
  return pid > 0 ? pid : -1;
}

// When the process `pid` started, in seconds since the epoch (from /proc: its start in clock ticks
// after boot, and the boot time); nullopt when no such process runs.
std::optional<double> process_start_time(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!stat || !std::getline(stat, text)) return std::nullopt;
  // Field 2 (the command) is parenthesised and may hold spaces: count fields after its last ')'.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(text.substr(close + 1));
  std::string field;
  unsigned long long start_ticks = 0;
  for (int index = 3; fields >> field; ++index) {
    if (index == 22) {
      start_ticks = std::strtoull(field.c_str(), nullptr, 10);
      break;
    }
  }
  std::ifstream proc_stat("/proc/stat");
  double boot = 0.0;
  for (std::string key; proc_stat >> key;) {
    if (key == "btime") {
      proc_stat >> boot;
      break;
    }
  }
  const long ticks = ::sysconf(_SC_CLK_TCK);
  return boot + static_cast<double>(start_ticks) / static_cast<double>(ticks > 0 ? ticks : 100);
}

}  // namespace

std::vector<fs::path> remove_stale_temp_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw StoreError("model store directory " + quoted(dir) + " does not exist or is not a directory");
  std::vector<fs::path> removed;
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const long pid = temp_file_pid(it->path().filename().string());
    if (pid < 0) continue;
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    const double written = static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
    const std::optional<double> started = process_start_time(pid);
    // The boot time has whole-second resolution: a process counts as younger than the file only
    // when it started more than 2 s after the last write.
    const bool stale = !started || *started > written + 2.0;
    if (!stale) continue;
    std::error_code rm;
    if (fs::remove(it->path(), rm)) {
      spdlog::info("model store: removed {} left by a writer that is gone (pid {})", quoted(it->path()), pid);
      removed.push_back(it->path());
    }
  }
  if (ec) throw StoreError("cannot list model store directory " + quoted(dir) + ": " + ec.message());
  return removed;
}

std::vector<std::string> list_models(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw StoreError("model store directory " + quoted(dir) + " does not exist or is not a directory");
  std::vector<std::string> skills;
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= 3 || name.compare(name.size() - 3, 3, ".h5") != 0) continue;
    const std::string stem = name.substr(0, name.size() - 3);
    std::error_code type_ec;
    if (is_valid_skill_name(stem) && it->is_regular_file(type_ec)) skills.push_back(stem);
  }
  if (ec) throw StoreError("cannot list model store directory " + quoted(dir) + ": " + ec.message());
  std::sort(skills.begin(), skills.end());
  return skills;
}

}  // namespace lsp::store
