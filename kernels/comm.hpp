// The ranks of a run and the few collectives the decomposition needs. A default Comm is
// one rank (every operation is a copy); with DEM_MPI it wraps an MPI communicator.
// Sums add the ranks' values in a fixed order (a binomial tree over the ranks), so that
// every rank gets the same bits and a P-rank run does not depend on message timing.
#pragma once
#include <vector>

#ifdef DEM_MPI
#include <mpi.h>
#endif

namespace dem {

class Comm {
 public:
  Comm() = default;  // one rank
#ifdef DEM_MPI
  explicit Comm(MPI_Comm c);
  MPI_Comm mpi() const { return comm_; }
#endif
  int rank() const { return rank_; }
  int size() const { return size_; }

  // v[k] summed over the ranks, in place, added in a fixed order.
  void sum(double* v, int n) const;
  double sum(double x) const { sum(&x, 1); return x; }
  double max(double x) const;
  double min(double x) const { return -max(-x); }
  // Exchange with two neighbours: `send` goes to rank `to`; returns what rank `from` sent.
  std::vector<double> sendrecv(const std::vector<double>& send, int to, int from) const;
  // The same with sizes known to both sides.
  void sendrecv(const double* send, int ns, int to, double* recv, int nr, int from) const;
  // send[r] goes to rank r; returns the messages received, concatenated in rank order.
  std::vector<double> alltoallv(const std::vector<std::vector<double>>& send) const;
  // Every rank's v, concatenated in rank order on rank 0 (empty elsewhere).
  std::vector<double> gather(const std::vector<double>& v) const;
  // True when the MPI library takes CUDA device memory in messages (a CUDA-aware Open
  // MPI, asked at run time); false without MPI or without such support.
  bool takes_device_buffers() const;

 private:
  int rank_ = 0, size_ = 1;
#ifdef DEM_MPI
  MPI_Comm comm_ = MPI_COMM_SELF;
#endif
};

}  // namespace dem
