// dem-trajectory-compare A B TOL: compares two dem-trajectory outputs.
//
// Lines starting with '#' are comments. Every other line is a label followed by
// numbers; the files must have the same labels and field counts, line by line. For
// each (label, column) the difference is measured relative to a scale, so that a
// component that happens to be near zero is not judged by its own tiny size:
//  - a label on several lines (particle rows): per column, the largest |value| of that
//    column over those lines in file A;
//  - a label on one line (a tensor such as h or the stress): the largest |value| on
//    the line (the tensor's max norm).
//   rel = max |a - b| / scale   (absolute when the scale is 0).
// Passes when every rel <= TOL. Prints the worst column.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Line {
  std::string label;
  std::vector<double> x;
};

bool read(const char* path, std::vector<Line>& out) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot open %s\n", path);
    return false;
  }
  std::string s;
  while (std::getline(in, s)) {
    if (s.empty() || s[0] == '#') continue;
    std::istringstream is(s);
    Line l;
    is >> l.label;
    std::string tok;
    while (is >> tok) l.x.push_back(std::strtod(tok.c_str(), nullptr));
    out.push_back(l);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s A B TOL\n", argv[0]);
    return 2;
  }
  const double tol = std::atof(argv[3]);
  std::vector<Line> a, b;
  if (!read(argv[1], a) || !read(argv[2], b)) return 2;
  if (a.size() != b.size() || a.empty()) {
    std::fprintf(stderr, "different or empty files: %zu vs %zu lines\n", a.size(), b.size());
    return 1;
  }
  std::map<std::pair<std::string, size_t>, double> scale, diff;
  std::map<std::string, int> lines_of;
  for (const Line& l : a) ++lines_of[l.label];
  for (size_t k = 0; k < a.size(); ++k) {
    if (a[k].label != b[k].label || a[k].x.size() != b[k].x.size()) {
      std::fprintf(stderr, "line %zu: structure differs ('%s' vs '%s')\n", k, a[k].label.c_str(),
                   b[k].label.c_str());
      return 1;
    }
    for (size_t c = 0; c < a[k].x.size(); ++c) {
      const auto key = std::make_pair(a[k].label, c);
      const double va = a[k].x[c], vb = b[k].x[c];
      if (!std::isfinite(va) || !std::isfinite(vb)) {
        std::fprintf(stderr, "line %zu column %zu: non-finite value\n", k, c);
        return 1;
      }
      double sc = std::abs(va);
      if (lines_of[a[k].label] == 1)
        for (double y : a[k].x) sc = std::max(sc, std::abs(y));
      scale[key] = std::max(scale[key], sc);
      diff[key] = std::max(diff[key], std::abs(va - vb));
    }
  }
  double worst = 0;
  std::pair<std::string, size_t> worst_key;
  bool ok = true;
  for (const auto& kv : diff) {
    const double s = scale[kv.first];
    const double rel = s > 0 ? kv.second / s : kv.second;
    if (rel > worst || worst_key.first.empty()) { worst = rel; worst_key = kv.first; }
    if (!(rel <= tol)) {
      ok = false;
      std::printf("FAIL %s column %zu: max |a-b| = %.3e, scale %.3e, relative %.3e > %.1e\n", kv.first.first.c_str(),
                  kv.first.second, kv.second, s, rel, tol);
    }
  }
  std::printf("dem-trajectory-compare: %zu lines, worst relative difference %.3e (%s column %zu), tolerance %.1e: %s\n",
              a.size(), worst, worst_key.first.c_str(), worst_key.second, tol, ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
