// A particle-size table (CSV): the diameters and the cumulative fraction at each, for
// protocol::SizeDistribution::Kind::Table. No Kokkos and no toml++ (host compilers only).
#pragma once
#include <string>
#include <vector>

namespace app {

struct SizeTable {
  std::vector<double> d, cum;  // by row, as in the file (checked by protocol::generate_sample)
};

// The first line that is not blank and does not start with '#' is the header; it names the
// columns `diameter` and `cumulative`, in any order, among any others (ignored). Throws
// std::runtime_error("PATH:LINE: why") on a missing column, a field that is not a number, a
// row with fewer fields than the header or fewer than 2 rows ("PATH: cannot open" on a
// file that cannot be read).
SizeTable read_size_table(const std::string& path);

}  // namespace app
