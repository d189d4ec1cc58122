#include "size_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace app {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string x; std::getline(in, x, ',');) f.push_back(trim(x));
  if (!line.empty() && line.back() == ',') f.emplace_back();  // getline drops a trailing empty field
  return f;
}

}  // namespace

SizeTable read_size_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const auto fail = [&](int line, const std::string& why) {
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + why);
  };
  SizeTable t;
  size_t cd = 0, cc = 0, ncol = 0;
  int lineno = 0, header = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const auto f = fields(s);
    if (!header) {
      header = lineno;
      ncol = f.size();
      const auto find = [&](const char* name) {
        for (size_t k = 0; k < f.size(); ++k)
          if (f[k] == name) return k;
        fail(lineno, std::string("no column named '") + name + "' in the header");
        return size_t(0);
      };
      cd = find("diameter"), cc = find("cumulative");
      continue;
    }
    if (f.size() < ncol)
      fail(lineno, std::to_string(f.size()) + " fields, the header has " + std::to_string(ncol));
    double v[2];
    const size_t col[2] = {cd, cc};
    for (int k = 0; k < 2; ++k) {
      const std::string& x = f[col[k]];
      const auto [end, ec] = std::from_chars(x.data(), x.data() + x.size(), v[k]);
      if (ec != std::errc() || end != x.data() + x.size() || !std::isfinite(v[k]))
        fail(lineno, (k ? "cumulative" : "diameter") + std::string(": not a number: '") + x + "'");
    }
    t.d.push_back(v[0]);
    t.cum.push_back(v[1]);
  }
  if (!header) fail(std::max(lineno, 1), "no header line (with columns 'diameter' and 'cumulative')");
  if (t.d.size() < 2) fail(lineno, std::to_string(t.d.size()) + " rows, need at least 2");
  return t;
}

}  // namespace app
