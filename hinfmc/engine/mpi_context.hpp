#pragma once
// Optional MPI (OpenMPI) for campaigns across ranks. MPI is initialized only when the
// process was started by mpirun (OMPI_COMM_WORLD_SIZE or PMI_SIZE in the environment), so
// a plain `hinfmc run` never pays for, or depends on, an MPI runtime. Built without MPI,
// every process is rank 0 of 1.
//
// Thread safety: MPI is initialized with MPI_THREAD_FUNNELED; only the thread that called
// run_campaign() communicates.
#include <cstdint>
#include <string>
#include <vector>

namespace hinfmc::study {

class MpiContext {
 public:
  /// The process-wide context: MPI_Init_thread on first use when launched by mpirun,
  /// MPI_Finalize at process exit.
  static MpiContext& instance();
  ~MpiContext();
  MpiContext(const MpiContext&) = delete;
  MpiContext& operator=(const MpiContext&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return size_ > 1; }

  void send(int destination, int tag, const std::vector<std::uint8_t>& bytes) const;
  std::vector<std::uint8_t> receive(int source, int tag) const;
  /// Whether a message from `source` with `tag` is waiting (it stays waiting).
  bool poll(int source, int tag) const;
  /// Logical AND of `ok` over all ranks (so every rank fails together on bad input).
  bool all(bool ok) const;
  void barrier() const;

 private:
  MpiContext();
  int rank_ = 0;
  int size_ = 1;
  [[maybe_unused]] bool initialized_here_ = false;  ///< read only when built with MPI
};

/// Whether this binary was built with MPI support.
bool built_with_mpi();

}  // namespace hinfmc::study
