// Tests of the HDF5 model store: bit-exact round trips, a clear error for each kind of corrupt file,
// atomic writes that leave the old file intact, listing, and concurrent loads.

#include <catch2/catch.hpp>

#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include <H5Cpp.h>

#include "common/store/model_store.hpp"
#include "tests/temp_dir.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using lsp::store::Model;
using lsp::store::NamedTT;
using lsp::store::StoreError;
using lsp::tt::Axis;
using lsp::tt::Grid;
using lsp::tt::TensorTrain;

namespace {

using TempDir = lsp::test::TempDir;

// ranks = r_0..r_d with r_0 = r_d = 1; entries standard normal from a fixed seed.
TensorTrain random_tt(const std::vector<int>& sizes, const std::vector<int>& ranks, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<Eigen::MatrixXd> cores;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    Eigen::MatrixXd c(ranks[k] * sizes[k], ranks[k + 1]);
    for (Eigen::Index j = 0; j < c.cols(); ++j)
      for (Eigen::Index i = 0; i < c.rows(); ++i) c(i, j) = normal(rng);
    cores.push_back(std::move(c));
  }
  return TensorTrain(std::move(cores), sizes);
}

// "value": 3 dims, ranks (1, 3, 2, 1); "advantage": 4 dims with two categorical axes.
Model make_model(std::uint64_t seed = 7) {
  Model m;
  m.skill = "push";
  Grid value_grid({Axis::continuous("x", -0.5, 0.5, 5), Axis::categorical("face", {0, 1, 2, 3}),
                   Axis::continuous("theta", -M_PI, M_PI, 7)});
  TensorTrain value = random_tt(value_grid.sizes(), {1, 3, 2, 1}, seed);
  m.tensors["value"] = NamedTT{value_grid, value};
  Grid adv_grid({Axis::continuous("x", -0.5, 0.5, 5), Axis::categorical("face", {0, 1, 2, 3}),
                 Axis::graded("theta", -M_PI, M_PI, 7, 2.0), Axis::categorical("mode", {-1.5, 2.0, 7.25})});
  m.tensors["advantage"] = NamedTT{adv_grid, random_tt(adv_grid.sizes(), {1, 2, 4, 3, 1}, seed + 1)};
  m.metadata = {{"dt", 0.1},
                {"gamma", 0.99},
                {"tiny", 1e-300},
                {"third", 1.0 / 3.0},
                {"iterations", 12},
                {"negative", -42},
                {"ok", true},
                {"nothing", nullptr},
                {"name", "pusher–slider ✓"},
                {"config", {{"rmax", 20}, {"eps", 1e-4}, {"faces", {"left", "right", "front", "back"}}}}};
  return m;
}

bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool bit_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

bool same_model(const Model& a, const Model& b) {
  if (a.skill != b.skill || a.metadata != b.metadata || a.tensors.size() != b.tensors.size()) return false;
  for (const auto& [name, ta] : a.tensors) {
    const auto it = b.tensors.find(name);
    if (it == b.tensors.end() || !(ta.grid == it->second.grid) || ta.tt.sizes() != it->second.tt.sizes() ||
        ta.tt.ranks() != it->second.tt.ranks())
      return false;
    for (int k = 0; k < ta.tt.dims(); ++k)
      if (!bit_equal(ta.tt.core(k), it->second.tt.core(k))) return false;
  }
  return true;
}

void require_same(const Model& a, const Model& b) {
  REQUIRE(a.skill == b.skill);
  REQUIRE(a.metadata == b.metadata);
  REQUIRE(a.metadata.dump() == b.metadata.dump());
  REQUIRE(a.tensors.size() == b.tensors.size());
  for (const auto& [name, ta] : a.tensors) {
    INFO("tensor " << name);
    REQUIRE(b.tensors.count(name) == 1);
    const NamedTT& tb = b.tensors.at(name);
    REQUIRE(ta.grid == tb.grid);
    for (int k = 0; k < ta.grid.dims(); ++k) {
      REQUIRE(ta.grid.axis(k).kind() == tb.grid.axis(k).kind());
      REQUIRE(bit_equal(ta.grid.axis(k).nodes(), tb.grid.axis(k).nodes()));
    }
    REQUIRE(ta.tt.sizes() == tb.tt.sizes());
    REQUIRE(ta.tt.ranks() == tb.tt.ranks());
    for (int k = 0; k < ta.tt.dims(); ++k) REQUIRE(bit_equal(ta.tt.core(k), tb.tt.core(k)));
  }
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::set<std::string> dir_entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

void write_string_attr(H5::H5Object& obj, const char* name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

void replace_int_attr(H5::H5Object& obj, const char* name, long long value) {
  obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_LLONG, &value);
}

void replace_string_attr(H5::H5Object& obj, const char* name, const std::string& value) {
  obj.removeAttr(name);
  write_string_attr(obj, name, value);
}

// The store's checksums (64-bit FNV-1a), restated here as the file format defines them, so that
// tests can make files that are corrupt in one specific way only.
std::uint64_t fnv1a_bytes(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

std::uint64_t fnv1a_words(const std::vector<double>& values) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const double v : values) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 0x100000001b3ULL;
  }
  return h;
}

void replace_u64_attr(H5::H5Object& obj, const char* name, std::uint64_t value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::STD_U64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_UINT64, &value);
}

// New values for an existing dataset, with a matching checksum.
void set_values(H5::DataSet& ds, const std::vector<double>& values) {
  ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
  replace_u64_attr(ds, "checksum", fnv1a_words(values));
}

// New metadata text with a matching checksum.
void set_metadata(H5::H5File& f, const std::string& text) {
  replace_string_attr(f, "metadata", text);
  replace_u64_attr(f, "metadata_checksum", fnv1a_bytes(text));
}

// Replaces a dataset by a float64 one of the given shape filled with value (with its checksum).
void replace_dataset(H5::H5File& f, const std::string& path, const std::vector<hsize_t>& dims, double value) {
  f.unlink(path);
  hsize_t count = 1;
  for (hsize_t n : dims) count *= n;
  std::vector<double> data(count, value);
  H5::DataSet ds = f.createDataSet(path, H5::PredType::IEEE_F64LE, H5::DataSpace(static_cast<int>(dims.size()), dims.data()));
  set_values(ds, data);
}

// A chunked dataset whose header claims the given (huge) shape but that stores nothing: HDF5 only
// allocates chunks when they are written.
void replace_with_huge_dataset(H5::H5File& f, const std::string& path, const std::vector<hsize_t>& dims) {
  f.unlink(path);
  H5::DSetCreatPropList plist;
  std::vector<hsize_t> chunk(dims.size(), 1);
  plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
  f.createDataSet(path, H5::PredType::IEEE_F64LE, H5::DataSpace(static_cast<int>(dims.size()), dims.data()), plist);
}

template <class Edit>
void edit_file(const fs::path& file, Edit&& edit) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  edit(f);
  f.close();
}

}  // namespace

TEST_CASE("store: round trip is bit-exact", "[store]") {
  TempDir dir;
  Model m = make_model();
  // Values whose bits a lossy path would change: signed zero, subnormal, extremes.
  Eigen::MatrixXd c0 = m.tensors["value"].tt.core(0);
  c0(0, 0) = -0.0;
  c0(1, 1) = std::numeric_limits<double>::denorm_min();
  c0(2, 2) = std::numeric_limits<double>::max();
  std::vector<Eigen::MatrixXd> cores{c0, m.tensors["value"].tt.core(1), m.tensors["value"].tt.core(2)};
  m.tensors["value"].tt = TensorTrain(cores, m.tensors["value"].tt.sizes());

  const fs::path file = lsp::store::model_path(dir.path(), m.skill);
  REQUIRE(file == dir / "push.h5");
  lsp::store::save_model(file, m);
  const Model loaded = lsp::store::load_model(file, {"value", "advantage"});
  require_same(m, loaded);
  REQUIRE(std::signbit(loaded.tensors.at("value").tt.core(0)(0, 0)));
  REQUIRE(loaded.tensor("advantage").grid.axis(3).is_categorical());
  REQUIRE(loaded.tensor("advantage").grid.axis(3).nodes() == std::vector<double>{-1.5, 2.0, 7.25});
  // A graded axis comes back graded, node for node.
  REQUIRE_FALSE(loaded.tensor("advantage").grid.axis(2).is_uniform());
  REQUIRE(bit_equal(loaded.tensor("advantage").grid.axis(2).nodes(), m.tensor("advantage").grid.axis(2).nodes()));
  REQUIRE(loaded.tensor("value").grid.axis(2).is_uniform());

  // Entries agree too (same cores, so exactly the same arithmetic).
  const std::vector<int> idx{4, 2, 6};
  REQUIRE(loaded.tensor("value").tt.at(idx) == m.tensor("value").tt.at(idx));

  const Model by_skill = lsp::store::load_skill(dir.path(), "push");
  require_same(m, by_skill);
  // The same model gives the same bytes (no timestamps in the file).
  const fs::path again = dir / "again.h5";
  lsp::store::save_model(again, m);
  REQUIRE(read_bytes(again) == read_bytes(file));
  fs::remove(again);
  // Only the model file is left: no temp files.
  REQUIRE(dir_entries(dir.path()) == std::set<std::string>{"push.h5"});
}

TEST_CASE("store: saving again replaces the model; empty tensors and metadata are fine", "[store]") {
  TempDir dir;
  const fs::path file = dir / "push.h5";
  lsp::store::save_model(file, make_model(1));
  const Model second = make_model(2);
  lsp::store::save_model(file, second);
  require_same(second, lsp::store::load_model(file));

  Model bare;
  bare.skill = "pick-2";
  lsp::store::save_model(dir / "pick-2.h5", bare);
  const Model loaded = lsp::store::load_model(dir / "pick-2.h5");
  REQUIRE(loaded.tensors.empty());
  REQUIRE(loaded.metadata == nlohmann::json::object());
  REQUIRE_THROWS_WITH(loaded.tensor("value"), Contains("model 'pick-2' has no tensor 'value' (it has: none)"));
}

TEST_CASE("store: missing, empty, truncated and non-HDF5 files", "[store]") {
  TempDir dir;
  const fs::path file = dir / "push.h5";
  const std::string f = "model file '" + file.string() + "'";

  REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + ": does not exist"));
  REQUIRE_THROWS_WITH(lsp::store::load_model(dir.path()), Contains("is not a regular file"));
  write_bytes(file, "");
  REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + ": is empty (0 bytes)"));

  std::mt19937_64 rng(2024);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  write_bytes(file, noise);
  REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + ": is not an HDF5 file"));

  lsp::store::save_model(file, make_model());
  const std::string good = read_bytes(file);
  REQUIRE(good.size() > 2000);
  for (std::size_t len : {std::size_t{1}, std::size_t{7}, std::size_t{8}, std::size_t{96}, std::size_t{700},
                          good.size() / 2, good.size() - 100, good.size() - 1}) {
    INFO("truncated to " << len << " of " << good.size() << " bytes");
    write_bytes(file, good.substr(0, len));
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f) && Contains("truncated"));
  }
}

TEST_CASE("store: HDF5 files that are not model store files", "[store]") {
  TempDir dir;
  const fs::path file = dir / "other.h5";
  {
    H5::H5File h(file.string(), H5F_ACC_TRUNC);
    hsize_t n = 3;
    h.createDataSet("foo", H5::PredType::IEEE_F64LE, H5::DataSpace(1, &n));
  }
  REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains("'" + file.string() + "': has no 'format' attribute: not an LSP model store file"));
  {
    H5::H5File h(file.string(), H5F_ACC_RDWR);
    write_string_attr(h, "format", "something-else");
  }
  REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains("has format 'something-else', expected 'lsp-model-store'"));
}

TEST_CASE("store: corrupt model files give clear errors", "[store]") {
  TempDir dir;
  const fs::path file = dir / "push.h5";
  const Model m = make_model();
  const std::string f = "model file '" + file.string() + "': ";
  // value: sizes (5, 4, 7), ranks (1, 3, 2, 1).
  const auto fresh = [&] { lsp::store::save_model(file, m); };

  SECTION("newer schema version") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_int_attr(h, "schema_version", lsp::store::schema_version + 1); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                        Contains(f + "has schema version 2, newer than this build reads (1)"));
  }
  SECTION("schema version 0") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_int_attr(h, "schema_version", 0); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "has schema version 0, expected 1..1"));
  }
  SECTION("missing attribute") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.removeAttr("skill"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "root has no attribute 'skill'"));
  }
  SECTION("attribute of the wrong type") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_string_attr(h, "schema_version", "1"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "root attribute 'schema_version' is not an integer"));
  }
  SECTION("metadata that is not JSON") {
    fresh();
    edit_file(file, [](H5::H5File& h) { set_metadata(h, "{\"dt\": 0.1,"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "metadata is not valid JSON"));
  }
  SECTION("metadata that does not match its checksum") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_string_attr(h, "metadata", "{\"dt\":0.2}"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "metadata does not match its checksum: corrupt"));
  }
  SECTION("core without a checksum") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.openDataSet("value/core_2").removeAttr("checksum"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' core_2 has no attribute 'checksum'"));
  }
  SECTION("metadata that is not an object") {
    fresh();
    edit_file(file, [](H5::H5File& h) { set_metadata(h, "[1, 2]"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "metadata is a JSON array, expected an object"));
  }
  SECTION("missing dataset") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.unlink("value/core_2"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' has no dataset 'core_2'"));
  }
  SECTION("missing grid axis") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.unlink("advantage/grid/axis_3"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'advantage' grid has 3 members, expected exactly axis_0..axis_3"));
  }
  SECTION("missing required tensor group") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.unlink("advantage"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file, {"value", "advantage"}),
                        Contains(f + "has no tensor group 'advantage' (it has: value)"));
  }
  SECTION("extra member in a tensor group") {
    fresh();
    edit_file(file, [](H5::H5File& h) { h.createGroup("value/stray"); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' has 5 members, expected exactly 'grid' and core_0..core_2"));
  }
  SECTION("root member that is not a group") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      hsize_t n = 2;
      h.createDataSet("loose", H5::PredType::IEEE_F64LE, H5::DataSpace(1, &n));
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "root member 'loose' is not a tensor group"));
  }
  SECTION("inconsistent core shapes: rank chain broken") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_dataset(h, "value/core_1", {4, 4, 2}, 0.5); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                        Contains(f + "tensor 'value' core_1 has shape (4, 4, 2) but its left rank must be 3 (the right rank of core_0)") &&
                            Contains("inconsistent core shapes"));
  }
  SECTION("inconsistent core shapes: r_0 != 1") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_dataset(h, "value/core_0", {2, 5, 3}, 0.5); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains("tensor 'value' core_0 has shape (2, 5, 3) but its left rank must be 1 (r_0 = 1)"));
  }
  SECTION("inconsistent core shapes: r_d != 1") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_dataset(h, "value/core_2", {2, 7, 3}, 0.5); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains("tensor 'value' core_2 has right rank 3, must be 1 (r_d = 1)"));
  }
  SECTION("core of the wrong rank") {
    fresh();
    edit_file(file, [](H5::H5File& h) { replace_dataset(h, "value/core_1", {12, 2}, 0.5); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' core_1 has 2 dimensions, expected 3"));
  }
  SECTION("core of the wrong element type") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      h.unlink("value/core_1");
      hsize_t dims[3] = {3, 4, 2};
      h.createDataSet("value/core_1", H5::PredType::STD_I32LE, H5::DataSpace(3, dims));
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' core_1 is not a floating-point dataset"));
  }
  SECTION("grid/core size mismatch") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      replace_dataset(h, "value/grid/axis_0", {6}, 0.0);
      H5::DataSet ds = h.openDataSet("value/grid/axis_0");
      // Uniform nodes on [-0.5, 0.5], so the only problem is the count.
      std::vector<double> exact(6);
      const Axis a = Axis::continuous("x", -0.5, 0.5, 6);
      for (int i = 0; i < 6; ++i) exact[i] = a.node(i);
      set_values(ds, exact);
      write_string_attr(ds, "name", "x");
      write_string_attr(ds, "kind", "continuous");
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                        Contains(f + "tensor 'value' core_0 has shape (1, 5, 3) but grid axis 0 ('x') has 6 nodes: grid/core size mismatch"));
  }
  SECTION("continuous axis with nodes that are not increasing") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      H5::DataSet ds = h.openDataSet("value/grid/axis_0");
      set_values(ds, {-0.5, 0.0, -0.2, 0.25, 0.5});
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' grid axis 0 nodes are not strictly increasing at index 2"));
  }
  SECTION("categorical axis with repeated values") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      H5::DataSet ds = h.openDataSet("value/grid/axis_1");
      set_values(ds, {0, 1, 1, 3});
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' grid axis 1") && Contains("distinct"));
  }
  SECTION("unknown axis kind") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      H5::DataSet ds = h.openDataSet("value/grid/axis_2");
      replace_string_attr(ds, "kind", "periodic");
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' grid axis 2 has kind 'periodic'"));
  }
  SECTION("NaN in a core") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      H5::DataSet ds = h.openDataSet("value/core_1");
      std::vector<double> data(3 * 4 * 2);
      ds.read(data.data(), H5::PredType::NATIVE_DOUBLE);
      data[(2 * 4 + 1) * 2 + 1] = std::numeric_limits<double>::quiet_NaN();  // element (2, 1, 1)
      ds.write(data.data(), H5::PredType::NATIVE_DOUBLE);
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' core_1 has a non-finite value (nan) at [2, 1, 1]"));
  }
  SECTION("Inf in a grid axis") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      H5::DataSet ds = h.openDataSet("advantage/grid/axis_3");
      const std::vector<double> values{-1.5, std::numeric_limits<double>::infinity(), 7.25};
      ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'advantage' grid axis 3 has a non-finite value (inf) at [1]"));
  }
  SECTION("absurd core sizes are refused before allocating") {
    fresh();
    // A consistent rank chain 1 -> 1e11 -> 2 -> 1 claiming 5e11 + 8e11 values (~10 TB).
    edit_file(file, [](H5::H5File& h) {
      replace_with_huge_dataset(h, "value/core_0", {1, 5, 100000000000ULL});
      replace_with_huge_dataset(h, "value/core_1", {100000000000ULL, 4, 2});
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                        Contains(f + "tensor 'value' core_0 claims shape (1, 5, 100000000000)") && Contains("corrupt header"));
  }
  SECTION("absurd grid axis size is refused before allocating") {
    fresh();
    edit_file(file, [](H5::H5File& h) {
      replace_with_huge_dataset(h, "value/grid/axis_0", {1000000000000ULL});
      H5::DataSet ds = h.openDataSet("value/grid/axis_0");
      write_string_attr(ds, "name", "x");
      write_string_attr(ds, "kind", "continuous");
    });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                        Contains(f + "tensor 'value' grid axis 0 claims shape (1000000000000,)") && Contains("corrupt header"));
  }
  SECTION("dataset whose data was never written") {
    fresh();
    // Small enough to pass the file-size bound, but no chunk is stored.
    edit_file(file, [](H5::H5File& h) { replace_with_huge_dataset(h, "value/core_1", {3, 4, 2}); });
    REQUIRE_THROWS_WITH(lsp::store::load_model(file), Contains(f + "tensor 'value' core_1 stores only 0 of its 192 bytes"));
  }
}

TEST_CASE("store: invalid models are rejected before writing and the old file stays", "[store]") {
  TempDir dir;
  const fs::path file = dir / "push.h5";
  const Model good = make_model(3);
  lsp::store::save_model(file, good);
  const std::string before = read_bytes(file);
  const std::string prefix = "cannot save model 'push' to '" + file.string() + "': ";

  SECTION("NaN in a core") {
    Model bad = make_model(4);
    const TensorTrain& v = bad.tensors["value"].tt;
    Eigen::MatrixXd c2 = v.core(2);
    c2(1 + 2 * 3, 0) = std::numeric_limits<double>::quiet_NaN();  // G_2[1, 3, 0]
    bad.tensors["value"].tt = TensorTrain({v.core(0), v.core(1), c2}, v.sizes());
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad), Contains(prefix + "tensor 'value' core 2 has a non-finite value (nan) at [1, 3, 0]"));
  }
  SECTION("grid and TT sizes disagree") {
    Model bad = make_model(4);
    bad.tensors["value"].grid = Grid({Axis::continuous("x", -0.5, 0.5, 6), Axis::categorical("face", {0, 1, 2, 3}),
                                      Axis::continuous("theta", -M_PI, M_PI, 7)});
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad),
                        Contains(prefix + "tensor 'value': grid axis 0 ('x') has 6 nodes but the TT has size 5"));
  }
  SECTION("grid and TT dimensions disagree") {
    Model bad = make_model(4);
    bad.tensors["value"].grid = bad.tensors["value"].grid.slice(0, 2);
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad), Contains(prefix + "tensor 'value': grid has 2 dimensions but the TT has 3"));
  }
  SECTION("empty tensor train") {
    Model bad = make_model(4);
    bad.tensors["policy"] = NamedTT{};
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad), Contains(prefix + "tensor 'policy' has no dimensions"));
  }
  SECTION("invalid names") {
    Model bad = make_model(4);
    bad.tensors["bad/name"] = bad.tensors["value"];
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad), Contains(prefix + "tensor name 'bad/name' is invalid"));
    Model bad_skill = make_model(4);
    bad_skill.skill = "../push";
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad_skill), Contains("skill name '../push' is invalid"));
    REQUIRE_THROWS_WITH(lsp::store::model_path(dir.path(), "-x"), Contains("skill name '-x' is invalid"));
  }
  SECTION("metadata that JSON cannot hold") {
    Model bad = make_model(4);
    bad.metadata["metrics"] = {{"loss", std::numeric_limits<double>::infinity()}};
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad), Contains(prefix + "metadata value at '/metrics/loss' is inf"));
    Model not_object = make_model(4);
    not_object.metadata = nlohmann::json::array({1, 2});
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, not_object), Contains(prefix + "metadata must be a JSON object, got array"));
    Model bad_utf8 = make_model(4);
    bad_utf8.metadata["name"] = std::string("\xff\xfe");
    REQUIRE_THROWS_WITH(lsp::store::save_model(file, bad_utf8), Contains(prefix + "metadata cannot be serialised"));
  }
  REQUIRE(read_bytes(file) == before);
  REQUIRE(dir_entries(dir.path()) == std::set<std::string>{"push.h5"});
  require_same(good, lsp::store::load_model(file));
}

TEST_CASE("store: failed writes leave no temp files and a clear error", "[store]") {
  TempDir dir;
  const Model m = make_model();

  // The directory is a regular file.
  write_bytes(dir / "not-a-dir", "x");
  REQUIRE_THROWS_WITH(lsp::store::save_model(dir / "not-a-dir" / "push.h5", m),
                      Contains("'" + (dir / "not-a-dir").string() + "' is not a directory"));
  // The directory does not exist.
  REQUIRE_THROWS_WITH(lsp::store::save_model(dir / "missing" / "push.h5", m),
                      Contains("directory '" + (dir / "missing").string() + "' does not exist"));

  // The rename fails after the temp file was fully written (the target is a non-empty directory):
  // the temp file must be removed and the target left as it was.
  const fs::path target = dir / "push.h5";
  fs::create_directory(target);
  write_bytes(target / "keep", "data");
  REQUIRE_THROWS_WITH(lsp::store::save_model(target, m),
                      Contains("cannot save model 'push' to '" + target.string() + "': cannot rename the temporary file over it"));
  REQUIRE(dir_entries(dir.path()) == std::set<std::string>{"not-a-dir", "push.h5"});
  REQUIRE(dir_entries(target) == std::set<std::string>{"keep"});
}

TEST_CASE("store: list_models lists only valid-looking model names", "[store]") {
  TempDir dir;
  REQUIRE(lsp::store::list_models(dir.path()).empty());
  lsp::store::save_model(dir / "push.h5", make_model());
  for (const char* name : {"pull.h5", "pivot_2.h5", "bad name.h5", ".h5", "-x.h5", "push.h5.tmp.123.abcdef", "notes.txt", "place.H5"})
    write_bytes(dir / name, "");
  fs::create_directory(dir / "dir.h5");
  REQUIRE(lsp::store::list_models(dir.path()) == std::vector<std::string>{"pivot_2", "pull", "push"});
  REQUIRE_THROWS_WITH(lsp::store::list_models(dir / "nope"), Contains("model store directory '" + (dir / "nope").string() + "' does not exist"));
  REQUIRE_THROWS_WITH(lsp::store::list_models(dir / "notes.txt"), Contains("is not a directory"));
}

TEST_CASE("store: load_skill checks the skill name in the file", "[store]") {
  TempDir dir;
  lsp::store::save_model(dir / "pull.h5", make_model());  // holds skill "push"
  REQUIRE_THROWS_WITH(lsp::store::load_skill(dir.path(), "pull"), Contains("holds skill 'push', expected 'pull'"));
}

TEST_CASE("store: concurrent loads and saves from several threads", "[store]") {
  TempDir dir;
  const Model m = make_model(11);
  const fs::path file = dir / "push.h5";
  lsp::store::save_model(file, m);

  constexpr int threads = 4, rounds = 10;
  std::vector<Model> loaded(threads * rounds);
  std::atomic<int> failures{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int i = 0; i < rounds; ++i) {
        try {
          loaded[t * rounds + i] = lsp::store::load_model(file);
          Model mine = make_model(100 + t);
          mine.skill = "skill" + std::to_string(t);
          lsp::store::save_model(dir / (mine.skill + ".h5"), mine);
          // All threads also replace one shared file: each rename is atomic, so it always holds
          // exactly one of their models.
          lsp::store::save_model(dir / "shared.h5", mine);
        } catch (const std::exception&) {
          ++failures;
        }
      }
    });
  for (auto& th : pool) th.join();
  REQUIRE(failures == 0);
  for (const Model& l : loaded) require_same(m, l);
  for (int t = 0; t < threads; ++t) {
    Model expect = make_model(100 + t);
    expect.skill = "skill" + std::to_string(t);
    require_same(expect, lsp::store::load_skill(dir.path(), expect.skill));
  }
  const Model shared = lsp::store::load_model(dir / "shared.h5");
  int matches = 0;
  for (int t = 0; t < threads; ++t) {
    Model candidate = make_model(100 + t);
    candidate.skill = "skill" + std::to_string(t);
    matches += same_model(candidate, shared) ? 1 : 0;
  }
  REQUIRE(matches == 1);
  REQUIRE(lsp::store::list_models(dir.path()) == std::vector<std::string>{"push", "shared", "skill0", "skill1", "skill2", "skill3"});
  REQUIRE(dir_entries(dir.path()).size() == 6);  // no temp files left
}

TEST_CASE("store: large metadata round trips", "[store]") {
  TempDir dir;
  Model m = make_model();
  // Larger than the 64 KiB an HDF5 object header message can hold.
  std::string big(300000, 'a');
  for (std::size_t i = 0; i < big.size(); i += 7) big[i] = static_cast<char>('a' + i % 26);
  m.metadata["curve"] = big;
  m.metadata["empty"] = "";
  lsp::store::save_model(dir / "push.h5", m);
  require_same(m, lsp::store::load_model(dir / "push.h5"));
}

TEST_CASE("store: a flipped bit in a core's data is caught by its checksum", "[store]") {
  TempDir dir;
  Model m = make_model();
  const double marker = 12345.678901234567;  // a value that appears nowhere else in the file
  Eigen::MatrixXd c1 = m.tensors["value"].tt.core(1);
  c1(4, 1) = marker;
  const TensorTrain& v = m.tensors["value"].tt;
  m.tensors["value"].tt = TensorTrain({v.core(0), c1, v.core(2)}, v.sizes());
  const fs::path file = dir / "push.h5";
  lsp::store::save_model(file, m);
  std::string bytes = read_bytes(file);
  char pattern[sizeof(double)];
  std::memcpy(pattern, &marker, sizeof(double));
  const std::size_t pos = bytes.find(std::string(pattern, sizeof(double)));
  REQUIRE(pos != std::string::npos);
  REQUIRE(bytes.find(std::string(pattern, sizeof(double)), pos + 1) == std::string::npos);
  bytes[pos + 3] ^= 0x10;  // a mantissa bit: still a finite number, so only the checksum can tell
  write_bytes(file, bytes);
  REQUIRE_THROWS_WITH(lsp::store::load_model(file),
                      Contains("model file '" + file.string() + "': tensor 'value' core_1 data does not match its checksum: corrupt"));
}

TEST_CASE("store: random byte corruption is detected or harmless, never a crash", "[store][fuzz]") {
  TempDir dir;
  const Model m = make_model();
  const fs::path file = dir / "push.h5";
  lsp::store::save_model(file, m);
  const std::string good = read_bytes(file);
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<std::size_t> position(0, good.size() - 1);
  std::uniform_int_distribution<int> mask(1, 255);
  int detected = 0, harmless = 0;
  std::vector<std::size_t> silent;  // positions where a corruption changed the model unnoticed
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes = good;
    const std::size_t pos = position(rng);
    // Even trials flip bits in one byte; odd trials overwrite a run of up to 16 bytes.
    const std::size_t run = trial % 2 == 0 ? 1 : std::min<std::size_t>(16, good.size() - pos);
    for (std::size_t i = 0; i < run; ++i) bytes[pos + i] = static_cast<char>(bytes[pos + i] ^ mask(rng));
    write_bytes(file, bytes);
    try {
      const Model loaded = lsp::store::load_model(file);
      if (same_model(m, loaded))
        ++harmless;
      else
        silent.push_back(pos);
    } catch (const StoreError& e) {
      REQUIRE_THAT(e.what(), Contains("model file '" + file.string() + "': "));
      ++detected;
    }
  }
  // No silent change is allowed: every byte that matters is under a checksum (HDF5's 32-bit
  // metadata checksums, the store's 64-bit FNV-1a of each dataset and of the metadata). A single
  // changed byte always changes FNV-1a; a changed run escapes a 32-bit checksum with probability
  // about 2^-32 per trial, so for 300 fixed-seed trials "none" is the expected and exact outcome.
  INFO("detected " << detected << ", harmless " << harmless);
  CAPTURE(silent);
  REQUIRE(silent.empty());
  REQUIRE(detected > 0);
}

TEST_CASE("store: temp files of killed writers are removed when the store is opened for writing", "[store]") {
  TempDir dir;
  // A model big enough that writing it takes a while, so that a kill lands inside a write.
  Model big;
  big.skill = "push";
  std::vector<Axis> axes;
  for (int k = 0; k < 8; ++k) axes.push_back(Axis::continuous("x" + std::to_string(k), -1.0, 1.0, 100));
  const Grid grid(axes);
  big.tensors["value"] = NamedTT{grid, random_tt(grid.sizes(), {1, 40, 40, 40, 40, 40, 40, 40, 1}, 3)};

  const auto temps_of = [&](pid_t pid) {
    std::set<std::string> out;
    const std::string prefix = "push.h5.tmp." + std::to_string(pid) + ".";
    for (const auto& name : dir_entries(dir.path()))
      if (name.rfind(prefix, 0) == 0) out.insert(name);
    return out;
  };
  // kill -9 of a writer in the middle of save_model: its temp file stays behind. The kill may land
  // between two writes (no temp file then), so try a few writers.
  std::set<std::string> stray;
  for (int attempt = 0; attempt < 5 && stray.empty(); ++attempt) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {  // the writer: never returns into the test runner
      try {
        for (;;) lsp::store::save_model(dir / "push.h5", big);
      } catch (...) {
      }
      ::_exit(1);
    }
    for (int i = 0; i < 3000 && temps_of(child).empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::kill(child, SIGKILL);
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    stray = temps_of(child);
  }
  REQUIRE(stray.size() == 1);

  // A live writer's temp file stays; one whose pid now belongs to a process that started after the
  // file was last written (the pid was reused) goes, as does the killed writer's.
  const std::string live = "pull.h5.tmp." + std::to_string(::getpid()) + ".1f";
  const std::string reused = "pick.h5.tmp." + std::to_string(::getpid()) + ".2e";
  write_bytes(dir / live, "x");
  write_bytes(dir / reused, "x");
  fs::last_write_time(dir / reused, fs::last_write_time(dir / reused) - std::chrono::hours(1));
  write_bytes(dir / "notes.h5.tmp", "x");
  const std::vector<fs::path> removed = lsp::store::remove_stale_temp_files(dir.path());
  std::set<std::string> removed_names;
  for (const auto& p : removed) removed_names.insert(p.filename().string());
  CHECK(removed_names == std::set<std::string>{*stray.begin(), reused});
  const std::set<std::string> left = dir_entries(dir.path());
  CHECK(left.count(live) == 1);
  CHECK(left.count("notes.h5.tmp") == 1);
  CHECK(left.count(*stray.begin()) == 0);
  REQUIRE_THROWS_WITH(lsp::store::remove_stale_temp_files(dir / "nope"), Contains("does not exist"));
}
