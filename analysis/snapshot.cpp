#include "snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "state_files.hpp"

namespace analysis {

namespace {

Mat2 mat(const app::Mat4& m) { return mat_from_rowmajor(m.data()); }

}  // namespace

double Snapshot::mean_diameter() const {
  if (p.empty()) return 1;
  double s = 0;
  for (const auto& q : p) s += 2 * q.r;
  return s / double(p.size());
}

Snapshot read_snapshot(const std::string& dir) {
  const app::StateFiles st = app::read_state_files(dir);
  const app::StateMeta& m = st.meta;
  Snapshot sn;
  sn.dir = dir;
  sn.label = m.label.empty() ? std::filesystem::path(dir).filename().string() : m.label;
  sn.stage = m.stage;
  sn.step = long(m.step);
  sn.time = m.time;
  sn.h = mat(m.h);
  sn.h_ref = mat(m.h_ref);
  sn.stress = mat(m.stress);
  sn.kn = m.kn; sn.kt = m.kt; sn.mu = m.mu; sn.f0 = m.f0;
  sn.bonds_broken = long(m.bonds_broken);

  const app::Table& pt = st.particles;
  const size_t cg = pt.col("gid"), cr = pt.col("r"), cx = pt.col("x"), cy = pt.col("y"), cvx = pt.col("vx"),
               cvy = pt.col("vy"), cth = pt.col("theta"), com = pt.col("omega"), cdx = pt.col("dux"),
               cdy = pt.col("duy"), csx = pt.col("sx"), csy = pt.col("sy"), cix = pt.col("imx"),
               ciy = pt.col("imy"), c0x = pt.col("s0x"), c0y = pt.col("s0y");
  sn.p.assign(pt.rows.size(), Particle{});
  for (const auto& w : pt.rows) {
    Particle& q = sn.p[size_t(w[cg])];  // ids checked by the reader
    q.gid = int(w[cg]);
    q.r = w[cr];
    q.x = {w[cx], w[cy]};
    q.v = {w[cvx], w[cvy]};
    q.theta = w[cth];
    q.omega = w[com];
    q.du = {w[cdx], w[cdy]};
    q.s = {w[csx], w[csy]};
    q.im = {int(std::lround(w[cix])), int(std::lround(w[ciy]))};
    q.s0 = {w[c0x], w[c0y]};
  }

  const app::Table& ct = st.contacts;
  const size_t ki = ct.col("i"), kj = ct.col("j"), kxi = ct.col("xi"), kyi = ct.col("yi"), klx = ct.col("lx"),
               kly = ct.col("ly"), kfe = ct.col("fel"), kfn = ct.col("fn"), kft = ct.col("ft"),
               kco = ct.col("cohesive");
  sn.c.reserve(ct.rows.size());
  for (const auto& w : ct.rows) {
    Contact c;
    c.i = int(w[ki]);
    c.j = int(w[kj]);
    c.xi = {w[kxi], w[kyi]};
    c.l = {w[klx], w[kly]};
    c.fel = w[kfe];
    c.fn = w[kfn];
    c.ft = w[kft];
    c.cohesive = w[kco] != 0;
    sn.c.push_back(c);
  }
  return sn;
}

std::vector<std::string> list_states(const std::string& run_dir) {
  namespace fs = std::filesystem;
  std::vector<std::pair<long, std::string>> found;
  const fs::path sd = fs::path(run_dir) / "state";
  if (!fs::is_directory(sd)) return {};
  for (const auto& e : fs::directory_iterator(sd)) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || name.empty() || name[0] == '.') continue;
    if (!fs::exists(e.path() / "meta.toml")) continue;
    long step = 0;
    try {
      step = long(app::read_meta((e.path() / "meta.toml").string()).step);
    } catch (const std::exception&) {
      continue;
    }
    found.emplace_back(step, name);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

}  // namespace analysis
