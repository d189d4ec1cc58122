#include "comm.hpp"

#include <algorithm>
#include <climits>
#include <stdexcept>

#if defined(DEM_MPI) && __has_include(<mpi-ext.h>)
#include <mpi-ext.h>  // Open MPI's extensions: MPIX_Query_cuda_support
#endif

namespace dem {

#ifdef DEM_MPI

bool Comm::takes_device_buffers() const {
#if defined(MPIX_CUDA_AWARE_SUPPORT) && MPIX_CUDA_AWARE_SUPPORT
  return MPIX_Query_cuda_support() == 1;
#else
  return false;
#endif
}

namespace {
void check(int err, const char* what) {
  if (err != MPI_SUCCESS) throw std::runtime_error(std::string("MPI error in ") + what);
}
int count_of(size_t n) {
  if (n > size_t(INT_MAX)) throw std::runtime_error("MPI message beyond 2^31 values");
  return int(n);
}
}  // namespace

Comm::Comm(MPI_Comm c) : comm_(c) {
  MPI_Comm_rank(c, &rank_);
  MPI_Comm_size(c, &size_);
}

// A binomial tree towards rank 0 in a fixed order (rank r adds the partial sums of
// r + 1, r + 2, r + 4, ... while they are below the next power of two), then rank 0's
// result to every rank: 2 log2 P messages deep, O(n) data a rank, and the same bits on
// every rank whatever the timing (MPI_Allreduce promises no order).
void Comm::sum(double* v, int n) const {
  if (size_ == 1) return;
  std::vector<double> part(static_cast<size_t>(n));
  for (int step = 1; step < size_; step *= 2) {
    if (rank_ % (2 * step) == step) {
      check(MPI_Send(v, n, MPI_DOUBLE, rank_ - step, 4, comm_), "Send");
      break;
    }
    if (rank_ + step < size_) {
      check(MPI_Recv(part.data(), n, MPI_DOUBLE, rank_ + step, 4, comm_, MPI_STATUS_IGNORE), "Recv");
      for (int k = 0; k < n; ++k) v[k] += part[size_t(k)];
    }
  }
  check(MPI_Bcast(v, n, MPI_DOUBLE, 0, comm_), "Bcast");
}

double Comm::max(double x) const {
  if (size_ == 1) return x;
  double m = x;
  check(MPI_Allreduce(&x, &m, 1, MPI_DOUBLE, MPI_MAX, comm_), "Allreduce");
  return m;
}

std::vector<double> Comm::sendrecv(const std::vector<double>& send, int to, int from) const {
  if (to == rank_ && from == rank_) return send;
  int ns = count_of(send.size()), nr = 0;
  check(MPI_Sendrecv(&ns, 1, MPI_INT, to, 1, &nr, 1, MPI_INT, from, 1, comm_, MPI_STATUS_IGNORE), "Sendrecv");
  std::vector<double> recv(static_cast<size_t>(nr));
  check(MPI_Sendrecv(send.data(), ns, MPI_DOUBLE, to, 2, recv.data(), nr, MPI_DOUBLE, from, 2, comm_,
                     MPI_STATUS_IGNORE), "Sendrecv");
  return recv;
}

void Comm::sendrecv(const double* send, int ns, int to, double* recv, int nr, int from) const {
  if (to == rank_ && from == rank_) { std::copy(send, send + ns, recv); return; }
  check(MPI_Sendrecv(send, ns, MPI_DOUBLE, to, 3, recv, nr, MPI_DOUBLE, from, 3, comm_, MPI_STATUS_IGNORE),
        "Sendrecv");
}

std::vector<double> Comm::alltoallv(const std::vector<std::vector<double>>& send) const {
  std::vector<int> sc(static_cast<size_t>(size_)), rc(static_cast<size_t>(size_)), sd(static_cast<size_t>(size_)), rd(static_cast<size_t>(size_));
  std::vector<double> flat;
  for (int r = 0; r < size_; ++r) {
    sc[size_t(r)] = count_of(send[size_t(r)].size());
    sd[size_t(r)] = count_of(flat.size());
    flat.insert(flat.end(), send[size_t(r)].begin(), send[size_t(r)].end());
  }
  check(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm_), "Alltoall");
  size_t total = 0;
  for (int r = 0; r < size_; ++r) { rd[size_t(r)] = count_of(total); total += size_t(rc[size_t(r)]); }
  std::vector<double> recv(total);
  check(MPI_Alltoallv(flat.data(), sc.data(), sd.data(), MPI_DOUBLE, recv.data(), rc.data(), rd.data(), MPI_DOUBLE,
                      comm_), "Alltoallv");
  return recv;
}

std::vector<double> Comm::gather(const std::vector<double>& v) const {
  const int n = count_of(v.size());
  std::vector<int> counts(static_cast<size_t>(size_)), displ(static_cast<size_t>(size_));
  check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_), "Gather");
  std::vector<double> all;
  if (rank_ == 0) {
    size_t total = 0;
    for (int r = 0; r < size_; ++r) { displ[size_t(r)] = count_of(total); total += size_t(counts[size_t(r)]); }
    all.resize(total);
  }
  check(MPI_Gatherv(v.data(), n, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, 0, comm_),
        "Gatherv");
  return all;
}

#else  // one rank: every exchange is with this rank

bool Comm::takes_device_buffers() const { return false; }
void Comm::sum(double*, int) const {}
double Comm::max(double x) const { return x; }
std::vector<double> Comm::sendrecv(const std::vector<double>& send, int, int) const { return send; }
void Comm::sendrecv(const double* send, int ns, int, double* recv, int, int) const { std::copy(send, send + ns, recv); }
std::vector<double> Comm::alltoallv(const std::vector<std::vector<double>>& send) const { return send.at(0); }
std::vector<double> Comm::gather(const std::vector<double>& v) const { return v; }

#endif

}  // namespace dem
