// The checkpoint file format (docs/checkpoint.md): a fixed header, then named, typed
// records. Pure C++ (no Kokkos) so that the decoder can be fuzzed on its own.
//
//   header  "DEM2DCKP" | u32 version | u32 0x01020304 (byte order) | u64 payload bytes |
//           u64 FNV-1a-64 of the payload
//   payload u32 record count, then per record:
//           u16 name length | name | u8 type | u8 rank (0-2) | u64 extent per rank | data
//
// Data are the raw little-endian elements in row-major order. decode() checks every
// length and the checksum before it returns, so a truncated, corrupted or foreign file
// is refused as a whole.
#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace app::ckpt {

constexpr uint32_t kVersion = 2;  // 2: p.density replaces p.mass and p.inertia
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Type : uint8_t { I32 = 1, I64 = 2, F32 = 3, F64 = 4, Text = 5 };

template <class T> constexpr Type type_of();
template <> constexpr Type type_of<int32_t>() { return Type::I32; }
template <> constexpr Type type_of<int64_t>() { return Type::I64; }
template <> constexpr Type type_of<float>() { return Type::F32; }
template <> constexpr Type type_of<double>() { return Type::F64; }

struct Record {
  Type type = Type::Text;
  std::vector<uint64_t> shape;  // empty: a scalar (or a text)
  std::string data;
  uint64_t count() const;
};

class Records {
 public:
  explicit Records(std::string source = "checkpoint") : source_(std::move(source)) {}

  template <class T>
  void put(const std::string& name, const std::vector<T>& v, std::vector<uint64_t> shape) {
    add(name, type_of<T>(), std::move(shape), v.data(), v.size() * sizeof(T));
  }
  template <class T> void put_scalar(const std::string& name, T x) { add(name, type_of<T>(), {}, &x, sizeof(T)); }
  void put_text(const std::string& name, const std::string& s) { add(name, Type::Text, {}, s.data(), s.size()); }

  // Adds a record; throws on a duplicate name or a size that does not match the shape.
  void insert(const std::string& name, Record r);

  bool has(const std::string& name) const { return map_.count(name) > 0; }
  // Checked access: missing record, wrong type or wrong rank throw CheckpointError.
  const Record& at(const std::string& name, Type type, size_t rank) const;
  template <class T> std::vector<T> get(const std::string& name, size_t rank) const {
    const Record& r = at(name, type_of<T>(), rank);
    std::vector<T> v(r.data.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), r.data.data(), r.data.size());
    return v;
  }
  template <class T> T scalar(const std::string& name) const { return get<T>(name, 0).at(0); }
  std::string text(const std::string& name) const { return at(name, Type::Text, 0).data; }

  [[noreturn]] void fail(const std::string& msg) const { throw CheckpointError(source_ + ": " + msg); }
  const std::map<std::string, Record>& map() const { return map_; }
  const std::string& source() const { return source_; }

 private:
  void add(const std::string& name, Type type, std::vector<uint64_t> shape, const void* data, size_t bytes);
  std::string source_;
  std::map<std::string, Record> map_;
};

std::string encode(const Records& r);
// Header (with checksum) + payload: a complete file around a payload.
std::string seal(const std::string& payload);
// `source` names the file in error messages.
Records decode(const std::string& bytes, const std::string& source);

}  // namespace app::ckpt
