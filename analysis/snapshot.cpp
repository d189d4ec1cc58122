#include "snapshot.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "files.hpp"

namespace analysis {

namespace {

struct Table {
  std::map<std::string, size_t> col;
  std::vector<std::vector<double>> rows;
  size_t at(const std::string& path, const std::string& name) const {
    auto it = col.find(name);
    if (it == col.end()) throw std::runtime_error(path + ": missing column '" + name + "'");
    return it->second;
  }
};

Table read_table(const std::string& path) {
  const std::string text = read_text(path);
  std::istringstream in(text);
  std::string line;
  Table t;
  while (std::getline(in, line) && (line.empty() || line[0] == '#')) {}
  {
    std::istringstream hs(line);
    std::string name;
    size_t k = 0;
    while (std::getline(hs, name, ',')) t.col[name] = k++;
  }
  const size_t ncol = t.col.size();
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(ncol);
    const char* p = line.c_str();
    while (*p) {
      char* end;
      row.push_back(std::strtod(p, &end));
      if (end == p) throw std::runtime_error(path + ": bad number in row " + std::to_string(t.rows.size() + 1));
      p = (*end == ',') ? end + 1 : end;
    }
    if (row.size() != ncol)
      throw std::runtime_error(path + ": row " + std::to_string(t.rows.size() + 1) + " has " +
                               std::to_string(row.size()) + " columns, expected " + std::to_string(ncol));
    t.rows.push_back(std::move(row));
  }
  return t;
}

Mat2 read_mat(const toml::table& t, const char* key, const std::string& file, bool required) {
  const toml::array* a = t[key].as_array();
  if (!a) {
    if (required) throw std::runtime_error(file + ": missing " + key);
    return Mat2::Zero();
  }
  if (a->size() != 4) throw std::runtime_error(file + ": " + key + ": expected 4 numbers");
  double v[4];
  for (size_t k = 0; k < 4; ++k) {
    auto x = (*a)[k].value<double>();
    if (!x) throw std::runtime_error(file + ": " + key + ": expected numbers");
    v[k] = *x;
  }
  return mat_from_rowmajor(v);
}

}  // namespace

double Snapshot::mean_diameter() const {
  if (p.empty()) return 1;
  double s = 0;
  for (const auto& q : p) s += 2 * q.r;
  return s / double(p.size());
}

Snapshot read_snapshot(const std::string& dir) {
  Snapshot sn;
  sn.dir = dir;
  sn.label = std::filesystem::path(dir).filename().string();
  const std::string mfile = dir + "/meta.toml";
  toml::table meta;
  try {
    meta = toml::parse_file(mfile);
  } catch (const std::exception& e) {
    throw std::runtime_error(mfile + ": " + e.what());
  }
  sn.label = meta["label"].value_or(sn.label);
  sn.stage = meta["stage"].value_or(std::string());
  sn.step = long(meta["step"].value_or(int64_t(0)));
  sn.time = meta["time"].value_or(0.0);
  sn.h = read_mat(meta, "h", mfile, true);
  sn.h_ref = meta["h_ref"].as_array() ? read_mat(meta, "h_ref", mfile, true) : sn.h;
  sn.stress = read_mat(meta, "stress", mfile, false);
  sn.kn = meta["kn"].value_or(0.0);
  sn.kt = meta["kt"].value_or(0.0);
  sn.mu = meta["mu"].value_or(0.0);
  sn.f0 = meta["f0"].value_or(0.0);
  sn.bonds_broken = long(meta["bonds_broken"].value_or(int64_t(0)));

  const std::string pfile = dir + "/particles.csv";
  const Table pt = read_table(pfile);
  const size_t cg = pt.at(pfile, "gid"), cr = pt.at(pfile, "r"), cx = pt.at(pfile, "x"), cy = pt.at(pfile, "y"),
               cvx = pt.at(pfile, "vx"), cvy = pt.at(pfile, "vy"), cth = pt.at(pfile, "theta"),
               com = pt.at(pfile, "omega"), cdx = pt.at(pfile, "dux"), cdy = pt.at(pfile, "duy"),
               csx = pt.at(pfile, "sx"), csy = pt.at(pfile, "sy"), cix = pt.at(pfile, "imx"),
               ciy = pt.at(pfile, "imy"), c0x = pt.at(pfile, "s0x"), c0y = pt.at(pfile, "s0y");
  const int n = int(pt.rows.size());
  const int nmeta = meta["n"].value_or(n);
  if (nmeta != n) throw std::runtime_error(pfile + ": " + std::to_string(n) + " rows, meta.toml says n = " + std::to_string(nmeta));
  sn.p.assign(size_t(n), Particle{});
  std::vector<char> seen(size_t(n), 0);
  for (const auto& w : pt.rows) {
    const int g = int(w[cg]);
    if (g < 0 || g >= n || seen[size_t(g)]) throw std::runtime_error(pfile + ": global ids must be 0..n-1, each once");
    seen[size_t(g)] = 1;
    Particle& q = sn.p[size_t(g)];
    q.gid = g;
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

  const std::string cfile = dir + "/contacts.csv";
  const Table ct = read_table(cfile);
  const size_t ki = ct.at(cfile, "i"), kj = ct.at(cfile, "j"), kxi = ct.at(cfile, "xi"), kyi = ct.at(cfile, "yi"),
               klx = ct.at(cfile, "lx"), kly = ct.at(cfile, "ly"), kfe = ct.at(cfile, "fel"),
               kfn = ct.at(cfile, "fn"), kft = ct.at(cfile, "ft"), kco = ct.at(cfile, "cohesive");
  sn.c.reserve(ct.rows.size());
  for (const auto& w : ct.rows) {
    Contact c;
    c.i = int(w[ki]);
    c.j = int(w[kj]);
    if (c.i < 0 || c.i >= n || c.j < 0 || c.j >= n || c.i == c.j)
      throw std::runtime_error(cfile + ": contact with a bad particle id");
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
      auto meta = toml::parse_file((e.path() / "meta.toml").string());
      step = long(meta["step"].value_or(int64_t(0)));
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
