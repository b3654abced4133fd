// MPI ranks as batch workers (built when MPI is found): rank 0 hands out tickets and writes the
// results, every other rank runs one job at a time in its own process.
#include <mpi.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "trainer/bench/batch/pool.hpp"
#include "trainer/bench/batch/runner.hpp"

namespace lsp::trainer::batch {
namespace {

constexpr int kTagJob = 1, kTagStop = 2, kTagResult = 3;

int launcher_size() {
  // Set by OpenMPI's mpirun (OMPI_*), by PMIx and by Hydra/Slurm launchers (PMI_SIZE).
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return 0;
}

bool ensure_init() {
  static const bool on = [] {
    if (launcher_size() <= 1) return false;
    int inited = 0;
    MPI_Initialized(&inited);
    if (!inited) MPI_Init(nullptr, nullptr);
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size > 1;
  }();
  return on;
}

void send(const std::string& s, int to, int tag) { MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD); }

std::string receive(int from, int tag, MPI_Status& st) {
  MPI_Probe(from, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

class MpiPool final : public detail::Pool {
 public:
  MpiPool() {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    for (int r = size - 1; r >= 1; --r) idle_.push_back(r);
    slots_ = size - 1;
  }
  ~MpiPool() override {
    // Every worker is idle once the runner stops waiting; tell each one to leave its loop.
    for (int r = 1; r <= slots_; ++r) send("", r, kTagStop);
  }
  int slots() const override { return slots_; }
  void start(const detail::Ticket& t) override {
    if (idle_.empty()) throw std::logic_error("batch: no idle MPI rank");
    const int r = idle_.back();
    idle_.pop_back();
    send(t.dump(), r, kTagJob);
  }
  detail::Finished wait() override {
    MPI_Status st;
    const nlohmann::json j = nlohmann::json::parse(receive(MPI_ANY_SOURCE, kTagResult, st));
    idle_.push_back(st.MPI_SOURCE);
    detail::Finished f;
    f.id = j.at("id").get<std::string>();
    f.ok = j.at("ok").get<bool>();
    f.row = j.at("row").get<Row>();
    f.error = j.at("error").get<std::string>();
    if (!f.ok) f.error += " (rank " + std::to_string(st.MPI_SOURCE) + ")";
    return f;
  }

 private:
  int slots_ = 0;
  std::vector<int> idle_;
};

}  // namespace

bool under_mpi() { return ensure_init(); }

int mpi_rank() {
  if (!ensure_init()) return 0;
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

void run_mpi_worker() {
  if (!ensure_init()) throw std::logic_error("run_mpi_worker: not under an MPI launcher");
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kTagStop) {
      receive(0, kTagStop, st);
      return;
    }
    const detail::Ticket t = nlohmann::json::parse(receive(0, kTagJob, st));
    spdlog::info("rank {}: job {}", mpi_rank(), t.at("id").get<std::string>());
    const detail::Finished f = detail::run_ticket(t);
    send(nlohmann::json{{"id", f.id}, {"ok", f.ok}, {"row", f.row}, {"error", f.error}}.dump(), 0, kTagResult);
  }
}

void finish_mpi() {
  int inited = 0, finalized = 0;
  MPI_Initialized(&inited);
  MPI_Finalized(&finalized);
  if (inited && !finalized) MPI_Finalize();
}

namespace detail {
std::unique_ptr<Pool> make_mpi_pool() { return std::make_unique<MpiPool>(); }
}  // namespace detail

}  // namespace lsp::trainer::batch
