#include "state_meta.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace app {

namespace {

toml::array array_of(const Mat4& m) { return toml::array{m[0], m[1], m[2], m[3]}; }

Mat4 read_mat(const toml::table& t, const char* key, const std::string& file) {
  const toml::array* a = t[key].as_array();
  if (!a || a->size() != 4) throw std::runtime_error(file + ": " + key + ": expected 4 numbers");
  Mat4 v;
  for (size_t k = 0; k < 4; ++k) {
    auto x = (*a)[k].value<double>();
    if (!x) throw std::runtime_error(file + ": " + key + ": expected numbers");
    v[k] = *x;
  }
  return v;
}

}  // namespace

std::string format_meta(const StateMeta& m) {
  toml::table meta{{"format", "dem2d-state"}, {"version", 1}, {"label", m.label}, {"stage", m.stage},
                   {"step", m.step}, {"time", m.time}, {"n", m.n},
                   {"contacts", m.contacts}, {"bonds_broken", m.bonds_broken},
                   {"h", array_of(m.h)}, {"hd", array_of(m.hd)}, {"hdd", array_of(m.hdd)},
                   {"hddd", array_of(m.hddd)}, {"h_ref", array_of(m.h_ref)},
                   {"stress", array_of(m.stress)}, {"kn", m.kn},
                   {"kt", m.kt}, {"mu", m.mu}, {"f0", m.f0}, {"density", m.density}};
  std::ostringstream ms;
  ms << meta << "\n";
  return ms.str();
}

StateMeta read_meta(const std::string& file) {
  toml::table meta;
  try {
    meta = toml::parse_file(file);
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": cannot read state: " + e.what());
  }
  if (meta["format"].value_or(std::string()) != "dem2d-state" || meta["version"].value_or(0) != 1)
    throw std::runtime_error(file + ": not a dem2d state, version 1");
  StateMeta m;
  m.n = meta["n"].value_or(0);
  m.h = read_mat(meta, "h", file); m.hd = read_mat(meta, "hd", file);
  m.hdd = read_mat(meta, "hdd", file); m.hddd = read_mat(meta, "hddd", file);
  m.h_ref = read_mat(meta, "h_ref", file);
  m.stage = meta["stage"].value_or(std::string());
  m.label = meta["label"].value_or(std::string());
  m.step = meta["step"].value_or(int64_t(0));
  m.time = meta["time"].value_or(0.0);
  m.bonds_broken = meta["bonds_broken"].value_or(int64_t(0));
  m.density = meta["density"].value_or(1.0);
  if (!(m.density > 0) || !std::isfinite(m.density)) throw std::runtime_error(file + ": density: must be positive");
  return m;
}

}  // namespace app
