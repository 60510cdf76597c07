// The few collective operations a sweep needs, over MPI when ddmr is built with it (DDMR_WITH_MPI)
// and the process was started by an MPI launcher, else trivially for one process.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ddmr::sweep_comm {

/// True when built with MPI and an MPI launcher started this process with more than one rank.
bool launched_with_mpi();

/// The process group of a sweep: MPI_COMM_WORLD, or this process alone.
class Group {
 public:
  Group();   ///< initialises MPI when launched_with_mpi()
  ~Group();  ///< finalises it
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Rank 0's value to every rank.
  void broadcast(std::uint64_t& value) const;
  void broadcast(std::string& value) const;
  /// The sum of every rank's `mine`, on rank 0 (others: their own value).
  std::uint64_t sum(std::uint64_t mine) const;
  /// Concatenates every rank's `mine` in rank order into `all` on rank 0 (others: untouched).
  void gather(const std::string& mine, std::string& all) const;

 private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace ddmr::sweep_comm
