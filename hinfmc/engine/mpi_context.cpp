#include "hinfmc/engine/mpi_context.hpp"

#include <cstdlib>
#include <stdexcept>

#ifdef HINFMC_HAVE_MPI
#include <mpi.h>
#endif

namespace hinfmc::study {

MpiContext& MpiContext::instance() {
  static MpiContext context;
  return context;
}

bool built_with_mpi() {
#ifdef HINFMC_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifdef HINFMC_HAVE_MPI

// Ipopt's sequential MUMPS (libdmumps_seq, libmumps_common_seq) exports dummy MPI_Init,
// MPI_Comm_rank, MPI_Finalize and MPI_Wtime, and it is loaded before libmpi, so those four
// names would silently bind to the dummies (every rank would be rank 0 of 1). Every call
// here therefore goes through MPI's profiling interface (PMPI_*), which only libmpi defines.

MpiContext::MpiContext() {
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMI_SIZE")) return;
  int already = 0;
  PMPI_Initialized(&already);
  if (!already) {
    int provided = 0;
    PMPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    initialized_here_ = true;
  }
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  PMPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiContext::~MpiContext() {
  if (initialized_here_) PMPI_Finalize();
}

void MpiContext::send(int destination, int tag, const std::vector<std::uint8_t>& bytes) const {
  PMPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, destination, tag,
            MPI_COMM_WORLD);
}

std::vector<std::uint8_t> MpiContext::receive(int source, int tag) const {
  MPI_Status status;
  PMPI_Probe(source, tag, MPI_COMM_WORLD, &status);
  int count = 0;
  PMPI_Get_count(&status, MPI_BYTE, &count);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count));
  PMPI_Recv(bytes.data(), count, MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

bool MpiContext::poll(int source, int tag) const {
  int waiting = 0;
  PMPI_Iprobe(source, tag, MPI_COMM_WORLD, &waiting, MPI_STATUS_IGNORE);
  return waiting != 0;
}

bool MpiContext::all(bool ok) const {
  if (!active()) return ok;
  int local = ok ? 1 : 0, global = 0;
  PMPI_Allreduce(&local, &global, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return global != 0;
}

void MpiContext::barrier() const {
  if (active()) PMPI_Barrier(MPI_COMM_WORLD);
}

#else

MpiContext::MpiContext() = default;
MpiContext::~MpiContext() = default;
void MpiContext::send(int, int, const std::vector<std::uint8_t>&) const {
  throw std::logic_error("MPI send in a build without MPI");
}
std::vector<std::uint8_t> MpiContext::receive(int, int) const {
  throw std::logic_error("MPI receive in a build without MPI");
}
bool MpiContext::poll(int, int) const {
  return false;
}
bool MpiContext::all(bool ok) const {
  return ok;
}
void MpiContext::barrier() const {}

#endif

}  // namespace hinfmc::study
