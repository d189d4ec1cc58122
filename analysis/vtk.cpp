#include "vtk.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include <fmt/format.h>

namespace analysis {

VtkArray VtkArray::scalar(std::string name, std::vector<double> v, bool integer) {
  VtkArray a;
  a.name = std::move(name);
  a.integer = integer;
  a.data = std::move(v);
  return a;
}

VtkArray VtkArray::vector(std::string name, const std::vector<Vec2>& v) {
  VtkArray a;
  a.name = std::move(name);
  a.components = 3;
  a.data.reserve(3 * v.size());
  for (const auto& x : v) { a.data.push_back(x.x()); a.data.push_back(x.y()); a.data.push_back(0); }
  return a;
}

namespace {

// Inline binary data: base64 of a UInt32 byte count followed by the little-endian values.
std::string base64(const std::string& raw) {
  static const char* T = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((raw.size() + 2) / 3 * 4 + 2);
  size_t k = 0;
  for (; k + 2 < raw.size(); k += 3) {
    const unsigned v = (unsigned char)raw[k] << 16 | (unsigned char)raw[k + 1] << 8 | (unsigned char)raw[k + 2];
    out += T[v >> 18]; out += T[(v >> 12) & 63]; out += T[(v >> 6) & 63]; out += T[v & 63];
  }
  if (k + 1 == raw.size()) {
    const unsigned v = (unsigned char)raw[k] << 16;
    out += T[v >> 18]; out += T[(v >> 12) & 63]; out += "==";
  } else if (k + 2 == raw.size()) {
    const unsigned v = (unsigned char)raw[k] << 16 | (unsigned char)raw[k + 1] << 8;
    out += T[v >> 18]; out += T[(v >> 12) & 63]; out += T[(v >> 6) & 63]; out += '=';
  }
  return out;
}

template <class T>
void append_le(std::string& raw, T x) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &x, sizeof(T));
  raw.append(reinterpret_cast<const char*>(b), sizeof(T));  // x86 and ARM hosts are little-endian
}

// kind: 'f' Float64, 'i' Int32, 'l' Int64.
void numbers(std::string& out, const std::vector<double>& v, char kind) {
  std::string raw;
  const size_t w = kind == 'i' ? 4 : 8;
  append_le<uint32_t>(raw, uint32_t(v.size() * w));
  for (double x : v) {
    if (kind == 'f') append_le<double>(raw, x);
    else if (kind == 'i') append_le<int32_t>(raw, std::isfinite(x) ? int32_t(std::llround(x)) : -1);
    else append_le<int64_t>(raw, std::isfinite(x) ? int64_t(std::llround(x)) : -1);
  }
  out += "          " + base64(raw) + "\n";
}

void arrays(std::string& out, const std::vector<VtkArray>& arrs) {
  for (const auto& a : arrs) {
    out += fmt::format("        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n",
                       a.integer ? "Int32" : "Float64", a.name, a.components);
    numbers(out, a.data, a.integer ? 'i' : 'f');
    out += "        </DataArray>\n";
  }
}

void points(std::string& out, const std::vector<Vec2>& x) {
  out += "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n";
  std::vector<double> v;
  v.reserve(3 * x.size());
  for (const auto& p : x) { v.push_back(p.x()); v.push_back(p.y()); v.push_back(0); }
  numbers(out, v, 'f');
  out += "        </DataArray>\n      </Points>\n";
}

void topology(std::string& out, const char* tag, size_t ncells, size_t per_cell) {
  out += fmt::format("      <{}>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">\n", tag);
  std::vector<double> conn(ncells * per_cell), off(ncells);
  for (size_t k = 0; k < conn.size(); ++k) conn[k] = double(k);
  for (size_t k = 0; k < ncells; ++k) off[k] = double((k + 1) * per_cell);
  numbers(out, conn, 'l');
  out += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">\n";
  numbers(out, off, 'l');
  out += fmt::format("        </DataArray>\n      </{}>\n", tag);
}

const char* kHead = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <PolyData>\n";
const char* kTail = "    </Piece>\n  </PolyData>\n</VTKFile>\n";

}  // namespace

std::string vtp_points(const std::vector<Vec2>& x, const std::vector<VtkArray>& point_data) {
  std::string out = kHead;
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                     x.size(), x.size());
  out += "      <PointData>\n";
  arrays(out, point_data);
  out += "      </PointData>\n";
  points(out, x);
  topology(out, "Verts", x.size(), 1);
  return out + kTail;
}

std::string vtp_segments(const std::vector<Segment>& seg, const std::vector<VtkArray>& cell_data) {
  std::vector<Vec2> x;
  x.reserve(2 * seg.size());
  for (const auto& s : seg) { x.push_back(s.a); x.push_back(s.b); }
  std::string out = kHead;
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                     x.size(), seg.size());
  out += "      <CellData>\n";
  arrays(out, cell_data);
  out += "      </CellData>\n";
  points(out, x);
  topology(out, "Lines", seg.size(), 2);
  return out + kTail;
}

std::string vtp_polygon(const std::vector<Vec2>& corners) {
  std::vector<Vec2> x(corners);
  if (!x.empty()) x.push_back(x.front());
  std::string out = kHead;
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"1\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                     x.size());
  points(out, x);
  topology(out, "Lines", 1, x.size());
  return out + kTail;
}

std::string pvd(const std::vector<PvdEntry>& entries) {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& e : entries)
    out += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"{}\"{} file=\"{}\"/>\n", e.time, e.part,
                       e.name.empty() ? "" : fmt::format(" name=\"{}\"", e.name), e.file);
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

}  // namespace analysis
