#include "tables.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace analysis {

CsvTable& CsvTable::add(std::string name, std::vector<double> values, bool integer) {
  cols_.push_back({std::move(name), std::move(values), integer});
  return *this;
}

std::string CsvTable::str() const {
  std::string out;
  if (!comment_.empty()) out += "# " + comment_ + "\n";
  const size_t n = cols_.empty() ? 0 : cols_.front().v.size();
  for (size_t c = 0; c < cols_.size(); ++c) {
    if (cols_[c].v.size() != n) throw std::logic_error("csv column " + cols_[c].name + ": length differs");
    out += (c ? "," : "") + cols_[c].name;
  }
  out += "\n";
  out.reserve(out.size() + n * cols_.size() * 12);
  for (size_t r = 0; r < n; ++r) {
    for (size_t c = 0; c < cols_.size(); ++c) {
      if (c) out += ',';
      const double x = cols_[c].v[r];
      if (!std::isfinite(x)) out += "nan";
      else if (cols_[c].integer) out += fmt::format("{}", (long long)std::llround(x));
      else out += fmt::format("{:.9g}", x);
    }
    out += '\n';
  }
  return out;
}

}  // namespace analysis
