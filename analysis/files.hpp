// Whole-file text I/O; every output is written to a temporary name and renamed.
#pragma once

#include <string>

namespace analysis {

std::string read_text(const std::string& path);  // throws std::runtime_error
void write_atomic(const std::string& path, const std::string& text);

}  // namespace analysis
