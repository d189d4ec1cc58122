#include "checkpoint_format.hpp"

namespace app::ckpt {

namespace {

constexpr char kMagic[8] = {'D', 'E', 'M', '2', 'D', 'C', 'K', 'P'};
constexpr uint32_t kByteOrder = 0x01020304;

uint64_t fnv1a(const char* p, size_t n) {
  uint64_t h = 1469598103934665603ULL;
  for (size_t k = 0; k < n; ++k) { h ^= uint8_t(p[k]); h *= 1099511628211ULL; }
  return h;
}

size_t element_size(Type t) {
  switch (t) {
    case Type::I32: case Type::F32: return 4;
    case Type::I64: case Type::F64: return 8;
    case Type::Text: return 1;
  }
  return 0;
}

const char* type_name(Type t) {
  switch (t) {
    case Type::I32: return "int32";
    case Type::I64: return "int64";
    case Type::F32: return "float32";
    case Type::F64: return "float64";
    case Type::Text: return "text";
  }
  return "unknown";
}

template <class T> void append(std::string& out, T x) { out.append(reinterpret_cast<const char*>(&x), sizeof(T)); }

// Bounds-checked reading of the payload.
class Cursor {
 public:
  Cursor(const std::string& b, size_t pos, const std::string& src) : b_(b), pos_(pos), src_(src) {}
  template <class T> T get() {
    T x;
    std::memcpy(&x, take(sizeof(T)), sizeof(T));
    return x;
  }
  const char* take(uint64_t n) {
    if (n > b_.size() - pos_) throw CheckpointError(src_ + ": truncated record data");
    const char* p = b_.data() + pos_;
    pos_ += size_t(n);
    return p;
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  const std::string& b_;
  size_t pos_;
  const std::string& src_;
};

}  // namespace

uint64_t Record::count() const {
  uint64_t c = 1;
  for (uint64_t e : shape) c *= e;
  return c;
}

void Records::add(const std::string& name, Type type, std::vector<uint64_t> shape, const void* data, size_t bytes) {
  insert(name, Record{type, std::move(shape), std::string(static_cast<const char*>(data), bytes)});
}

void Records::insert(const std::string& name, Record r) {
  if (name.empty() || name.size() > 0xffff || r.shape.size() > 2) fail("bad record name or rank: '" + name + "'");
  if (r.type != Type::Text && r.count() * element_size(r.type) != r.data.size())
    fail("record '" + name + "': shape and size differ");
  if (!map_.emplace(name, std::move(r)).second) fail("duplicate record '" + name + "'");
}

const Record& Records::at(const std::string& name, Type type, size_t rank) const {
  auto it = map_.find(name);
  if (it == map_.end()) fail("record '" + name + "' is missing");
  const Record& r = it->second;
  if (r.type != type)
    fail("record '" + name + "' holds " + type_name(r.type) + ", expected " + type_name(type));
  if (r.shape.size() != rank)
    fail("record '" + name + "' has rank " + std::to_string(r.shape.size()) + ", expected " + std::to_string(rank));
  return r;
}

std::string encode(const Records& rs) {
  std::string payload;
  append(payload, uint32_t(rs.map().size()));
  for (const auto& [name, r] : rs.map()) {
    append(payload, uint16_t(name.size()));
    payload += name;
    append(payload, uint8_t(r.type));
    append(payload, uint8_t(r.shape.size()));
    for (uint64_t e : r.shape) append(payload, e);
    if (r.type == Type::Text) append(payload, uint64_t(r.data.size()));
    payload += r.data;
  }
  return seal(payload);
}

std::string seal(const std::string& payload) {
  std::string out(kMagic, 8);
  append(out, kVersion);
  append(out, kByteOrder);
  append(out, uint64_t(payload.size()));
  append(out, fnv1a(payload.data(), payload.size()));
  return out + payload;
}

Records decode(const std::string& b, const std::string& src) {
  auto fail = [&](const std::string& m) -> void { throw CheckpointError(src + ": " + m); };
  if (b.size() < kHeaderBytes || std::memcmp(b.data(), kMagic, 8) != 0) fail("not a dem2d checkpoint");
  uint32_t version, order;
  uint64_t size, sum;
  std::memcpy(&version, b.data() + 8, 4);
  std::memcpy(&order, b.data() + 12, 4);
  std::memcpy(&size, b.data() + 16, 8);
  std::memcpy(&sum, b.data() + 24, 8);
  if (order != kByteOrder) fail("written on a machine of the other byte order");
  if (version != kVersion)
    fail("checkpoint format version " + std::to_string(version) + "; this build reads version " +
         std::to_string(kVersion) + " only");
  if (size != b.size() - kHeaderBytes)
    fail("truncated or extended: header says " + std::to_string(size) + " payload bytes, file has " +
         std::to_string(b.size() - kHeaderBytes));
  if (fnv1a(b.data() + kHeaderBytes, size_t(size)) != sum) fail("checksum mismatch (corrupted file)");

  Records rs(src);
  Cursor c(b, kHeaderBytes, src);
  const uint32_t n = c.get<uint32_t>();
  for (uint32_t k = 0; k < n; ++k) {
    const uint16_t len = c.get<uint16_t>();
    const std::string name(c.take(len), len);
    const uint8_t type = c.get<uint8_t>(), rank = c.get<uint8_t>();
    if (type < 1 || type > 5) fail("record '" + name + "': unknown type " + std::to_string(type));
    if (rank > 2) fail("record '" + name + "': rank " + std::to_string(rank));
    std::vector<uint64_t> shape(rank);
    uint64_t count = 1;
    for (auto& e : shape) {
      e = c.get<uint64_t>();
      if (e != 0 && count > (uint64_t(1) << 40) / e) fail("record '" + name + "': implausible shape");
      count *= e;
    }
    const Type t = Type(type);
    const uint64_t bytes = t == Type::Text ? c.get<uint64_t>() : count * element_size(t);
    if (t == Type::Text && rank != 0) fail("record '" + name + "': a text has rank 0");
    const char* data = c.take(bytes);
    rs.insert(name, Record{t, std::move(shape), std::string(data, size_t(bytes))});
  }
  if (!c.done()) fail("trailing bytes after the last record");
  return rs;
}

}  // namespace app::ckpt
