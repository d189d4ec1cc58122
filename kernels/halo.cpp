#include "halo.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "binning.hpp"

namespace dem {

namespace {

using Range = Kokkos::RangePolicy<ExecSpace>;

template <class V> constexpr int components() { return V::rank == 2 ? 2 : 1; }

View1<double> to_device(const std::vector<double>& v) {
  View1<double> d("halo_buffer", v.size());
  Kokkos::deep_copy(d, Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(v.data(), v.size()));
  return d;
}
std::vector<double> to_host(const View1<double>& d) {
  std::vector<double> v(d.extent(0));
  Kokkos::deep_copy(Kokkos::View<double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(v.data(), v.size()), d);
  return v;
}
View1<int> to_device(const std::vector<int>& v) {
  View1<int> d("halo_index", v.size());
  Kokkos::deep_copy(d, Kokkos::View<const int*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(v.data(), v.size()));
  return d;
}

// buf(k W + off + c) = view(idx(k), c): rows of one field into records of width W.
template <class V>
void pack_rows(const V& view, const View1<int>& idx, const View1<double>& buf, int W, int off) {
  const int C = components<V>();
  Kokkos::parallel_for("dem::halo_pack", Range(0, int(idx.extent(0))), KOKKOS_LAMBDA(int k) {
    for (int c = 0; c < C; ++c) {
      if constexpr (V::rank == 2) buf(k * W + off + c) = double(view(idx(k), c));
      else buf(k * W + off + c) = double(view(idx(k)));
    }
  });
}
// view(at + k, c) = buf(k W + off + c) for k < m.
template <class V>
void unpack_rows(const V& view, int at, int m, const View1<double>& buf, int W, int off) {
  using T = typename V::value_type;
  const int C = components<V>();
  Kokkos::parallel_for("dem::halo_unpack", Range(0, m), KOKKOS_LAMBDA(int k) {
    for (int c = 0; c < C; ++c) {
      if constexpr (V::rank == 2) view(at + k, c) = T(buf(k * W + off + c));
      else view(at + k) = T(buf(k * W + off + c));
    }
  });
}
template <class V>
void copy_rows(const V& out, const V& in, const View1<int>& idx) {
  const int C = components<V>();
  Kokkos::parallel_for("dem::halo_keep", Range(0, int(idx.extent(0))), KOKKOS_LAMBDA(int k) {
    for (int c = 0; c < C; ++c) {
      if constexpr (V::rank == 2) out(k, c) = in(idx(k), c);
      else out(k) = in(idx(k));
    }
  });
}

int record_width(const Particles& p) {
  int w = 0;
  p.for_each_field([&](const char*, const auto& v) { w += components<std::decay_t<decltype(v)>>(); });
  return w;
}

// Every registered field of particles idx, as records of width W (particle-major).
std::vector<double> pack_records(const Particles& p, const std::vector<int>& idx, int W) {
  const View1<int> id = to_device(idx);
  View1<double> buf("halo_records", idx.size() * size_t(W));
  int off = 0;
  p.for_each_field([&](const char*, const auto& v) {
    pack_rows(v, id, buf, W, off);
    off += components<std::decay_t<decltype(v)>>();
  });
  return to_host(buf);
}

// What a ghost carries: what the pair pass and the diagnostics read of a second member.
constexpr int kGhostWidth = 7;  // s (2), v (2), omega, radius, gid
constexpr int kUpdateWidth = 5;  // s, v, omega

// Wraps the owned s into [0, 1)^2 as binning does (counting images) and returns each
// owned particle's rank.
std::vector<int> wrap_and_locate(Particles& p, const Decomposition& g) {
  View1<int> dest("halo_dest", p.n);
  auto s = p.s; auto image = p.image;
  Kokkos::parallel_for("dem::halo_locate", Range(0, p.n), KOKKOS_LAMBDA(int i) {
    for (int d = 0; d < 2; ++d) {
      const real f = dem::floor(s(i, d));
      s(i, d) -= f;
      if (s(i, d) >= real(1)) s(i, d) = 0;
      image(i, d) += int(f);
    }
    dest(i) = g.owner(s(i, 0), s(i, 1));
  });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dest);
  return std::vector<int>(h.data(), h.data() + p.n);
}

// The history of the pairs of particles idx in list nl, as (gid_lo, gid_hi, ft, cohesive)
// records: only pairs with some (a spring or a bond).
std::vector<double> pair_records(const NeighborList& nl, const View1<int>& gid_d, const std::vector<int>& idx) {
  std::vector<double> out;
  if (nl.n_pairs == 0 || idx.empty()) return out;
  const auto H = Kokkos::HostSpace();
  auto off = Kokkos::create_mirror_view_and_copy(H, nl.offsets);
  auto toff = Kokkos::create_mirror_view_and_copy(H, nl.t_offsets);
  auto tp = Kokkos::create_mirror_view_and_copy(H, nl.t_pairs);
  auto pi = Kokkos::create_mirror_view_and_copy(H, nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(H, nl.pair_j);
  auto ft = Kokkos::create_mirror_view_and_copy(H, nl.ft);
  auto coh = Kokkos::create_mirror_view_and_copy(H, nl.cohesive);
  auto gid = Kokkos::create_mirror_view_and_copy(H, gid_d);
  const auto add = [&](int a, int b, int k) {
    if (ft(k) == 0 && coh(k) == 0) return;
    out.insert(out.end(), {double(std::min(a, b)), double(std::max(a, b)), double(ft(k)), double(coh(k))});
  };
  for (int i : idx) {
    for (int q = off(i); q < off(i + 1); ++q) add(gid(i), gid(pj(q)), q);
    for (int q = toff(i); q < toff(i + 1); ++q) add(gid(i), gid(pi(tp(q))), tp(q));
  }
  return out;
}

// The table of CarriedHistory from pair records (the first of equal keys kept: records
// arrive in rank order, so the choice does not depend on timing).
void set_table(CarriedHistory& c, const std::vector<double>& rec) {
  struct Entry { long long key; double ft; int coh; };
  std::vector<Entry> e;
  for (size_t k = 0; k + 3 < rec.size(); k += 4)
    e.push_back({pair_key(int(rec[k]), int(rec[k + 1])), rec[k + 2], int(rec[k + 3])});
  std::stable_sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  e.erase(std::unique(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.key == b.key; }), e.end());
  c.keys = View1<long long>("carried_keys", e.size());
  c.ft = View1<creal>("carried_ft", e.size());
  c.cohesive = View1<int>("carried_cohesive", e.size());
  auto hk = Kokkos::create_mirror_view(c.keys); auto hf = Kokkos::create_mirror_view(c.ft);
  auto hc = Kokkos::create_mirror_view(c.cohesive);
  for (size_t k = 0; k < e.size(); ++k) { hk(k) = e[k].key; hf(k) = creal(e[k].ft); hc(k) = e[k].coh; }
  Kokkos::deep_copy(c.keys, hk); Kokkos::deep_copy(c.ft, hf); Kokkos::deep_copy(c.cohesive, hc);
}

// One swap's message: device buffers straight to MPI where the library takes them
// (DEM_MPI_DEVICE_BUFFERS: a CUDA-aware MPI), host copies otherwise.
void exchange(const Comm& comm, const View1<double>& send, int to, const View1<double>& recv, int from) {
  Kokkos::fence();
#ifdef DEM_MPI_DEVICE_BUFFERS
  comm.sendrecv(send.data(), int(send.extent(0)), to, recv.data(), int(recv.extent(0)), from);
#else
  auto hs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), send);
  auto hr = Kokkos::create_mirror_view(recv);
  comm.sendrecv(hs.data(), int(hs.extent(0)), to, hr.data(), int(hr.extent(0)), from);
  Kokkos::deep_copy(recv, hr);
#endif
}

}  // namespace

real Halo::cutoff(const Particles& p, const NeighborList& nl) const {
  return 2 * real(comm_.max(double(max_radius(p)))) + nl.skin;
}

void Halo::take(Particles& p, const std::vector<int>& keep, const std::vector<double>& arrived) const {
  const int W = record_width(p), m = int(arrived.size()) / W, n_keep = int(keep.size());
  const View1<int> id = to_device(keep);
  const View1<double> rec = to_device(arrived);
  int off = 0;
  p.for_each_field([&](const char*, auto& view) {
    using V = std::decay_t<decltype(view)>;
    V out(view.label(), size_t(n_keep + m));
    copy_rows(out, view, id);
    unpack_rows(out, n_keep, m, rec, W, off);
    off += components<V>();
    view = out;
  });
  p.n = n_keep + m;
  p.n_ghost = 0;
}

void Halo::rebuild(Particles& p, NeighborList& nl, const Cell& cell, bool sort) {
  CarriedHistory carry;
  carry.old = nl;
  carry.old_gid = p.gid;
  const real rc = cutoff(p, nl);
  const int P = comm_.size(), me = comm_.rank();
  const std::vector<int> dest = wrap_and_locate(p, grid_);
  std::vector<int> keep;
  std::vector<std::vector<int>> leave(static_cast<size_t>(P));
  for (int i = 0; i < p.n; ++i) (dest[size_t(i)] == me ? keep : leave[size_t(dest[size_t(i)])]).push_back(i);
  const int W = record_width(p);
  std::vector<std::vector<double>> out(static_cast<size_t>(P)), hist(static_cast<size_t>(P));
  for (int r = 0; r < P; ++r) {
    if (leave[size_t(r)].empty()) continue;
    out[size_t(r)] = pack_records(p, leave[size_t(r)], W);
    hist[size_t(r)] = pair_records(nl, p.gid, leave[size_t(r)]);
  }
  const std::vector<double> arrived = comm_.alltoallv(out);
  set_table(carry, comm_.alltoallv(hist));
  take(p, keep, arrived);
  std::vector<int> prev = keep;
  prev.resize(size_t(p.n), -1);
  if (sort) {
    Bins b;
    bin_particles(p, cell, rc, b);
    p.permute(b.members);
    auto perm = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.members);
    std::vector<int> sorted(prev.size());
    for (size_t k = 0; k < prev.size(); ++k) sorted[k] = prev[size_t(perm(k))];
    prev = sorted;
  }
  carry.prev = to_device(prev);
  finish(p, nl, cell, rc, carry);
}

void Halo::adopt(Particles& all, NeighborList& nl, const Cell& cell) {
  CarriedHistory carry;
  const real rc = cutoff(all, nl);
  const std::vector<int> dest = wrap_and_locate(all, grid_);
  std::vector<int> keep;
  for (int i = 0; i < all.n; ++i)
    if (dest[size_t(i)] == comm_.rank()) keep.push_back(i);
  set_table(carry, pair_records(nl, all.gid, keep));
  take(all, keep, {});
  carry.prev = to_device(std::vector<int>(size_t(all.n), -1));
  const int builds = nl.builds;
  finish(all, nl, cell, rc, carry);
  nl.builds = builds;  // the copy's count: re-sorting keeps its cadence
}

void Halo::finish(Particles& p, NeighborList& nl, const Cell& cell, real rc, const CarriedHistory& carry) {
  exchange_ghosts(p, cell, rc);
  build_neighbors(nl, p, cell, false, &carry);
  nl.r_max = (rc - nl.skin) / 2;
}

void Halo::exchange_ghosts(Particles& p, const Cell& cell, real rc) {
  swaps_.clear();
  p.n_ghost = 0;
  const Vec2 w = reduced_widths(cell, rc);
  for (int d = 0; d < 2; ++d) {
    const int parts = grid_.parts(d);
    if (parts == 1) continue;  // the minimum image covers the periodic copies
    const real wd = d == 0 ? w.x : w.y, lo = grid_.lo(d), hi = grid_.hi(d);
    if (real(1) / real(parts) < wd)
      throw std::runtime_error("the cell has become too narrow for " + std::to_string(parts) + " ranks along " +
                               (d == 0 ? "x" : "y") + ": a region is thinner than the neighbour cutoff " +
                               std::to_string(double(rc)) + "; run on fewer ranks");
    const int down = d == 0 ? grid_.rank_at(grid_.ix - 1, grid_.iy) : grid_.rank_at(grid_.ix, grid_.iy - 1);
    const int up = d == 0 ? grid_.rank_at(grid_.ix + 1, grid_.iy) : grid_.rank_at(grid_.ix, grid_.iy + 1);
    auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.s);
    std::vector<int> lower, upper, both;
    for (int i = 0; i < p.n_local(); ++i) {
      const bool l = s(i, d) - lo < wd, u = hi - s(i, d) < wd;
      if (l) lower.push_back(i);
      if (u) upper.push_back(i);
      if (l || u) both.push_back(i);
    }
    std::vector<Swap> phase;
    if (down == up) {  // two regions along d: one neighbour on both sides, each particle sent once
      phase.push_back({down, down, to_device(both)});
    } else {
      phase.push_back({down, up, to_device(lower)});
      phase.push_back({up, down, to_device(upper)});
    }
    for (Swap& sw : phase) {
      const int ns = int(sw.send.extent(0));
      View1<double> buf("halo_ghosts", size_t(ns) * kGhostWidth);
      pack_rows(p.s, sw.send, buf, kGhostWidth, 0);
      pack_rows(p.v, sw.send, buf, kGhostWidth, 2);
      pack_rows(p.omega, sw.send, buf, kGhostWidth, 4);
      pack_rows(p.radius, sw.send, buf, kGhostWidth, 5);
      pack_rows(p.gid, sw.send, buf, kGhostWidth, 6);
      Kokkos::fence();
      const View1<double> rec = to_device(comm_.sendrecv(to_host(buf), sw.to, sw.from));
      sw.first = p.n_local();
      sw.count = int(rec.extent(0)) / kGhostWidth;
      p.for_each_field([&](const char*, auto& view) { Kokkos::resize(view, size_t(sw.first + sw.count)); });
      unpack_rows(p.s, sw.first, sw.count, rec, kGhostWidth, 0);
      unpack_rows(p.v, sw.first, sw.count, rec, kGhostWidth, 2);
      unpack_rows(p.omega, sw.first, sw.count, rec, kGhostWidth, 4);
      unpack_rows(p.radius, sw.first, sw.count, rec, kGhostWidth, 5);
      unpack_rows(p.gid, sw.first, sw.count, rec, kGhostWidth, 6);
      p.n_ghost += sw.count;
      swaps_.push_back(sw);
    }
  }
  ghosts_ = p.n_ghost;
}

void Halo::update_ghosts(Particles& p) const {
  for (const Swap& sw : swaps_) {
    View1<double> send("halo_send", sw.send.extent(0) * kUpdateWidth), recv("halo_recv", size_t(sw.count) * kUpdateWidth);
    pack_rows(p.s, sw.send, send, kUpdateWidth, 0);
    pack_rows(p.v, sw.send, send, kUpdateWidth, 2);
    pack_rows(p.omega, sw.send, send, kUpdateWidth, 4);
    exchange(comm_, send, sw.to, recv, sw.from);
    unpack_rows(p.s, sw.first, sw.count, recv, kUpdateWidth, 0);
    unpack_rows(p.v, sw.first, sw.count, recv, kUpdateWidth, 2);
    unpack_rows(p.omega, sw.first, sw.count, recv, kUpdateWidth, 4);
  }
}

void Halo::update_ghosts(const View1<int>& field) const {
  for (const Swap& sw : swaps_) {
    View1<double> send("halo_send", sw.send.extent(0)), recv("halo_recv", size_t(sw.count));
    pack_rows(field, sw.send, send, 1, 0);
    exchange(comm_, send, sw.to, recv, sw.from);
    unpack_rows(field, sw.first, sw.count, recv, 1, 0);
  }
}

}  // namespace dem
