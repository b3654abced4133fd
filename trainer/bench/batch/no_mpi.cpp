// The batch runner without MPI (built when MPI is not found): local worker processes only.
#include <stdexcept>

#include "trainer/bench/batch/pool.hpp"
#include "trainer/bench/batch/runner.hpp"

namespace lsp::trainer::batch {

bool under_mpi() { return false; }
int mpi_rank() { return 0; }
void run_mpi_worker() { throw std::logic_error("run_mpi_worker: this lsp-bench was built without MPI"); }
void finish_mpi() {}

namespace detail {
std::unique_ptr<Pool> make_mpi_pool() { throw std::logic_error("make_mpi_pool: this lsp-bench was built without MPI"); }
}  // namespace detail

}  // namespace lsp::trainer::batch
