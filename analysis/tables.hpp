// Column-oriented CSV tables for RUN/analysis/ (a '#' comment line, a header, rows;
// NaN written as nan, which numpy reads).
#pragma once

#include <string>
#include <vector>

namespace analysis {

class CsvTable {
 public:
  explicit CsvTable(std::string comment = "") : comment_(std::move(comment)) {}
  CsvTable& add(std::string name, std::vector<double> values, bool integer = false);
  std::string str() const;  // throws std::logic_error when the columns differ in length

 private:
  struct Column { std::string name; std::vector<double> v; bool integer; };
  std::string comment_;
  std::vector<Column> cols_;
};

}  // namespace analysis
