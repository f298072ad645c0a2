// Building records (msgpack maps with string keys) and reading fields out of them with clear errors.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <msgpack.hpp>

namespace wh::io {

// A msgpack map under construction. Keys are packed in insertion order, so output bytes are reproducible.
class Map {
 public:
  Map() : packer_(body_) {}
  Map(const Map& other) : body_(), packer_(body_), count_(other.count_) { body_.write(other.body_.data(), other.body_.size()); }
  Map& operator=(const Map& other) {
    if (this != &other) {
      body_.clear();
      body_.write(other.body_.data(), other.body_.size());
      count_ = other.count_;
    }
    return *this;
  }

  // Add key = value for any type msgpack can pack (numbers, bool, strings, std::vector, std::array...).
  template <typename T>
  Map& put(std::string_view key, const T& value) {
    packer_.pack_str(static_cast<uint32_t>(key.size()));
    packer_.pack_str_body(key.data(), static_cast<uint32_t>(key.size()));
    packer_.pack(value);
    ++count_;
    return *this;
  }
  Map& put(std::string_view key, const char* value) { return put(key, std::string_view(value)); }
  Map& put(std::string_view key, std::string_view value);
  Map& put(std::string_view key, const Map& value);
  Map& put(std::string_view key, const std::vector<Map>& values);

  // Number of entries so far.
  uint32_t size() const { return count_; }
  // Empty again, keeping its buffer (a record rebuilt every control step without allocating).
  void clear() {
    body_.clear();
    count_ = 0;
  }
  // Append the complete map (header and body) to a buffer.
  void pack_into(msgpack::sbuffer& out) const;
  // The complete map as bytes.
  std::string bytes() const;

 private:
  msgpack::sbuffer body_;
  msgpack::packer<msgpack::sbuffer> packer_;
  uint32_t count_ = 0;
};

// Read-only view of one record, with the context needed for one-line errors ("FILE: byte N: field 'x': expected ...").
class Fields {
 public:
  Fields(const msgpack::object& obj, std::string context);

  bool has(std::string_view key) const;
  const msgpack::object& get(std::string_view key) const;            // throws if missing
  const msgpack::object* find(std::string_view key) const;           // nullptr if missing
  double number(std::string_view key) const;                         // int or float
  int64_t integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  std::string string(std::string_view key) const;
  std::vector<double> numbers(std::string_view key, std::optional<size_t> expected_size = {}) const;
  std::vector<float> floats(std::string_view key, std::optional<size_t> expected_size = {}) const;
  // Exactly n finite numbers into out, without allocating (errors name the field and the count found).
  void numbers_into(std::string_view key, size_t n, double* out) const;
  std::vector<std::string> strings(std::string_view key) const;
  std::array<double, 3> vec3(std::string_view key) const;
  Fields map(std::string_view key) const;
  std::vector<Fields> maps(std::string_view key) const;
  const msgpack::object& object() const { return obj_; }
  const std::string& context() const { return context_; }

  // An error naming this record and a field.
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;

 private:
  const msgpack::object& obj_;
  std::string context_;
};

// True for msgpack's integer and float types.
bool is_number(const msgpack::object& o);
// The numeric value of an int or float object (callers check is_number first).
double as_number(const msgpack::object& o);

}  // namespace wh::io
