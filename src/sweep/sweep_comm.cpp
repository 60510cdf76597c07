#include "sweep_comm.hpp"

#include <cstdlib>
#include <stdexcept>

#ifdef DDMR_WITH_MPI
#include <mpi.h>
#endif

namespace ddmr::sweep_comm {

namespace {

/// The world size an MPI launcher announces in the environment (OpenMPI, MPICH/Hydra, PMIx), or 1.
long launcher_size() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(var)) {
      const long n = std::strtol(v, nullptr, 10);
      if (n > 0) return n;
    }
  }
  return 1;
}

}  // namespace

#ifdef DDMR_WITH_MPI

bool launched_with_mpi() { return launcher_size() > 1; }

Group::Group() {
  if (!launched_with_mpi()) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  mpi_ = true;
}

Group::~Group() {
  if (!mpi_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

void Group::broadcast(std::uint64_t& value) const {
  if (!mpi_) return;
  unsigned long long v = value;
  MPI_Bcast(&v, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  value = v;
}

void Group::broadcast(std::string& value) const {
  if (!mpi_) return;
  std::uint64_t n = value.size();
  broadcast(n);
  value.resize(n);
  if (n > 0) MPI_Bcast(value.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
}

std::uint64_t Group::sum(std::uint64_t mine) const {
  if (!mpi_) return mine;
  unsigned long long v = mine, total = 0;
  MPI_Reduce(&v, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  return rank_ == 0 ? total : mine;
}

void Group::gather(const std::string& mine, std::string& all) const {
  if (!mpi_) {
    all = mine;
    return;
  }
  int n = static_cast<int>(mine.size());
  std::vector<int> sizes(rank_ == 0 ? size_ : 0), offsets;
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rank_ == 0) {
    offsets.resize(size_);
    long total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[r] = static_cast<int>(total);
      total += sizes[r];
    }
    if (total > 0x7fffffffL) throw std::runtime_error("sweep block too large to gather");
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(mine.data(), n, MPI_CHAR, rank_ == 0 ? all.data() : nullptr, sizes.data(),
              offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
}

#else

bool launched_with_mpi() { return false; }
Group::Group() = default;
Group::~Group() = default;
void Group::broadcast(std::uint64_t&) const {}
void Group::broadcast(std::string&) const {}
std::uint64_t Group::sum(std::uint64_t mine) const { return mine; }
void Group::gather(const std::string& mine, std::string& all) const { all = mine; }

#endif

}  // namespace ddmr::sweep_comm
