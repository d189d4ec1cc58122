// A small JSON value (ordered objects) with a parser and a writer, enough to merge
// the analysis results into summary.json without disturbing the other keys.
// Numbers read from a file keep their text, so untouched values are written back exactly.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace analysis {

class Json {
 public:
  enum class Type { Null, Bool, Number, String, Array, Object };

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool b) : type_(Type::Bool), bool_(b) {}
  Json(double x);  // NaN and infinities become null
  Json(int x) : Json(double(x)) {}
  Json(long x) : Json(double(x)) {}
  Json(long long x) : Json(double(x)) {}
  Json(size_t x) : Json(double(x)) {}
  Json(const char* s) : type_(Type::String), str_(s) {}
  Json(std::string s) : type_(Type::String), str_(std::move(s)) {}

  static Json array() { Json j; j.type_ = Type::Array; return j; }
  static Json object() { Json j; j.type_ = Type::Object; return j; }
  static Json parse(const std::string& text);  // throws std::runtime_error

  Type type() const { return type_; }
  bool is_object() const { return type_ == Type::Object; }
  bool is_array() const { return type_ == Type::Array; }
  bool is_number() const { return type_ == Type::Number; }
  bool is_string() const { return type_ == Type::String; }
  double number() const { return num_; }
  bool boolean() const { return bool_; }
  const std::string& string() const { return str_; }

  // Arrays.
  void push_back(Json v);
  size_t size() const { return type_ == Type::Array ? arr_.size() : obj_.size(); }
  const Json& at(size_t k) const { return arr_.at(k); }

  // Objects: keys keep their order; set() replaces in place or appends.
  void set(const std::string& key, Json v);
  const Json* find(const std::string& key) const;
  const std::vector<std::pair<std::string, Json>>& items() const { return obj_; }

  // Two-space indented text.
  std::string dump(int indent = 2) const;

 private:
  void write(std::string& out, int indent, int level) const;
  Type type_ = Type::Null;
  bool bool_ = false;
  double num_ = 0;
  std::string str_;  // string value, or a number's text
  std::vector<Json> arr_;
  std::vector<std::pair<std::string, Json>> obj_;
  friend class JsonParser;
};

}  // namespace analysis
