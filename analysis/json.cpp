#include "json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

namespace analysis {

Json::Json(double x) {
  if (!std::isfinite(x)) return;  // null
  type_ = Type::Number;
  num_ = x;
  str_ = fmt::format("{}", x);
}

void Json::push_back(Json v) {
  if (type_ == Type::Null) type_ = Type::Array;
  if (type_ != Type::Array) throw std::runtime_error("json: push_back on a non-array");
  arr_.push_back(std::move(v));
}

void Json::set(const std::string& key, Json v) {
  if (type_ == Type::Null) type_ = Type::Object;
  if (type_ != Type::Object) throw std::runtime_error("json: set on a non-object");
  for (auto& kv : obj_)
    if (kv.first == key) { kv.second = std::move(v); return; }
  obj_.emplace_back(key, std::move(v));
}

const Json* Json::find(const std::string& key) const {
  for (const auto& kv : obj_)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

namespace {

void write_string(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20) out += fmt::format("\\u{:04x}", unsigned(c));
        else out += char(c);
    }
  }
  out += '"';
}

}  // namespace

void Json::write(std::string& out, int indent, int level) const {
  const std::string pad(size_t(indent * (level + 1)), ' '), pad0(size_t(indent * level), ' ');
  switch (type_) {
    case Type::Null: out += "null"; break;
    case Type::Bool: out += bool_ ? "true" : "false"; break;
    case Type::Number: out += str_; break;
    case Type::String: write_string(out, str_); break;
    case Type::Array:
      if (arr_.empty()) { out += "[]"; break; }
      out += "[\n";
      for (size_t k = 0; k < arr_.size(); ++k) {
        out += pad;
        arr_[k].write(out, indent, level + 1);
        out += k + 1 < arr_.size() ? ",\n" : "\n";
      }
      out += pad0 + "]";
      break;
    case Type::Object:
      if (obj_.empty()) { out += "{}"; break; }
      out += "{\n";
      for (size_t k = 0; k < obj_.size(); ++k) {
        out += pad;
        write_string(out, obj_[k].first);
        out += ": ";
        obj_[k].second.write(out, indent, level + 1);
        out += k + 1 < obj_.size() ? ",\n" : "\n";
      }
      out += pad0 + "}";
      break;
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  write(out, indent, 0);
  out += "\n";
  return out;
}

class JsonParser {
 public:
  explicit JsonParser(const std::string& t) : t_(t) {}

  Json document() {
    Json v = value(0);
    ws();
    if (k_ != t_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("json: " + what + " at offset " + std::to_string(k_));
  }
  void ws() {
    while (k_ < t_.size() && (t_[k_] == ' ' || t_[k_] == '\n' || t_[k_] == '\t' || t_[k_] == '\r')) ++k_;
  }
  char peek() { ws(); if (k_ >= t_.size()) fail("unexpected end"); return t_[k_]; }
  void expect(char c) { if (peek() != c) fail(std::string("expected '") + c + "'"); ++k_; }
  bool literal(const char* w) {
    const std::string s(w);
    if (t_.compare(k_, s.size(), s) == 0) { k_ += s.size(); return true; }
    return false;
  }

  static void utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) out += char(cp);
    else if (cp < 0x800) { out += char(0xC0 | (cp >> 6)); out += char(0x80 | (cp & 0x3F)); }
    else if (cp < 0x10000) {
      out += char(0xE0 | (cp >> 12)); out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
    } else {
      out += char(0xF0 | (cp >> 18)); out += char(0x80 | ((cp >> 12) & 0x3F));
      out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
    }
  }
  unsigned hex4() {
    if (k_ + 4 > t_.size()) fail("bad \\u escape");
    unsigned v = 0;
    for (int n = 0; n < 4; ++n) {
      const char c = t_[k_++];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= unsigned(c - '0');
      else if (c >= 'a' && c <= 'f') v |= unsigned(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= unsigned(c - 'A' + 10);
      else fail("bad \\u escape");
    }
    return v;
  }
  std::string str() {
    expect('"');
    std::string out;
    for (;;) {
      if (k_ >= t_.size()) fail("unterminated string");
      const char c = t_[k_++];
      if (c == '"') break;
      if (c != '\\') { out += c; continue; }
      if (k_ >= t_.size()) fail("unterminated string");
      const char e = t_[k_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && t_.compare(k_, 2, "\\u") == 0) {
            k_ += 2;
            const unsigned lo = hex4();
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(out, cp);
          break;
        }
        default: fail("bad escape");
      }
    }
    return out;
  }
  Json value(int depth) {
    if (depth > 200) fail("nesting too deep");
    const char c = peek();
    if (c == '{') {
      ++k_;
      Json o = Json::object();
      if (peek() == '}') { ++k_; return o; }
      for (;;) {
        std::string key = str();
        expect(':');
        o.obj_.emplace_back(std::move(key), value(depth + 1));
        if (peek() == ',') { ++k_; continue; }
        expect('}');
        return o;
      }
    }
    if (c == '[') {
      ++k_;
      Json a = Json::array();
      if (peek() == ']') { ++k_; return a; }
      for (;;) {
        a.arr_.push_back(value(depth + 1));
        if (peek() == ',') { ++k_; continue; }
        expect(']');
        return a;
      }
    }
    if (c == '"') return Json(str());
    if (literal("true")) return Json(true);
    if (literal("false")) return Json(false);
    if (literal("null")) return Json();
    if (c == '-' || (c >= '0' && c <= '9')) {
      const char* b = t_.c_str() + k_;
      char* e = nullptr;
      const double x = std::strtod(b, &e);
      if (e == b) fail("bad number");
      Json n;
      n.type_ = Json::Type::Number;
      n.num_ = x;
      n.str_.assign(b, size_t(e - b));
      k_ += size_t(e - b);
      return n;
    }
    fail("unexpected character");
  }

  const std::string& t_;
  size_t k_ = 0;
};

Json Json::parse(const std::string& text) { return JsonParser(text).document(); }

}  // namespace analysis
