// VTK XML PolyData (.vtp; arrays inline binary, base64 with a UInt32 byte count, so NaN
// survives) and ParaView collection (.pvd) writers. Points are
// written as (x1, x2, 0): physical coordinates, axis 1 (axial) along ParaView's X.
#pragma once

#include <string>
#include <vector>

#include "chains.hpp"

namespace analysis {

struct VtkArray {
  std::string name;
  int components = 1;        // 1, or 3 for vectors (written as (v1, v2, 0) from 2-vectors)
  bool integer = false;
  std::vector<double> data;  // size = components * n
  static VtkArray scalar(std::string name, std::vector<double> v, bool integer = false);
  static VtkArray vector(std::string name, const std::vector<Vec2>& v);
};

// Points as vertices with point data.
std::string vtp_points(const std::vector<Vec2>& x, const std::vector<VtkArray>& point_data);
// Segments as lines (two points each) with cell data, one value per segment.
std::string vtp_segments(const std::vector<Segment>& seg, const std::vector<VtkArray>& cell_data);
// Closed polygon (the cell outline).
std::string vtp_polygon(const std::vector<Vec2>& corners);

struct PvdEntry {
  double time = 0;
  int part = 0;
  std::string file;  // relative to the .pvd
  std::string name;  // optional name attribute
};
std::string pvd(const std::vector<PvdEntry>& entries);

}  // namespace analysis
