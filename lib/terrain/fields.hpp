// The checked field readers terrain records (record.cpp) and stream headers (stream.cpp) share: each failure
// names the record and the field.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/record.hpp"

namespace wh::terrain::detail {

// An integer field within [lo, hi], or an error naming the field.
inline int int_in(const io::Fields& f, std::string_view key, int64_t lo, int64_t hi) {
  int64_t v = f.integer(key);
  if (v < lo || v > hi) f.fail(key, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v);
}

// A finite number above zero, or an error naming the field.
inline double positive(const io::Fields& f, std::string_view key) {
  double v = f.number(key);
  if (!(v > 0)) f.fail(key, "a positive number");
  return v;
}

// A finite number at or above zero, or an error naming the field.
inline double non_negative(const io::Fields& f, std::string_view key) {
  double v = f.number(key);
  if (!(v >= 0)) f.fail(key, "a number >= 0");
  return v;
}

// Exactly two numbers, as a point in the plane.
inline std::array<double, 2> vec2(const io::Fields& f, std::string_view key) {
  std::vector<double> v = f.numbers(key, 2);
  return {v[0], v[1]};
}

// An unsigned 64-bit field (seeds), accepting any non-negative msgpack integer.
inline uint64_t unsigned_field(const io::Fields& f, std::string_view key) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail(key, "a non-negative integer");
  return o.via.u64;
}

}  // namespace wh::terrain::detail
