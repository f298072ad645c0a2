// Field validation shared by the network, optimiser and normaliser records.
#include "nn/serial.hpp"

#include <cfloat>
#include <cmath>
#include <string>

namespace wh::nn {

namespace {

// Integral value of a number object, or fails naming the field.
int64_t integral(const io::Fields& f, std::string_view key, const msgpack::object& o, const std::string& expected) {
  if (o.type == msgpack::type::POSITIVE_INTEGER && o.via.u64 <= static_cast<uint64_t>(INT64_MAX))
    return static_cast<int64_t>(o.via.u64);
  if (o.type == msgpack::type::NEGATIVE_INTEGER) return o.via.i64;
  f.fail(key, expected);
}

}  // namespace

int read_size(const io::Fields& f, std::string_view key, int max) {
  const std::string expected = "an integer from 1 to " + std::to_string(max);
  const int64_t v = integral(f, key, f.get(key), expected);
  if (v < 1 || v > max) f.fail(key, expected);
  return static_cast<int>(v);
}

std::vector<int> read_sizes(const io::Fields& f, std::string_view key, int max, size_t max_count) {
  const std::string expected =
      "an array of at most " + std::to_string(max_count) + " integers from 1 to " + std::to_string(max);
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::ARRAY || o.via.array.size > max_count) f.fail(key, expected);
  std::vector<int> out;
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const int64_t v = integral(f, key, o.via.array.ptr[i], expected);
    if (v < 1 || v > max) f.fail(key, expected);
    out.push_back(static_cast<int>(v));
  }
  return out;
}

void read_floats_into(const io::Fields& f, std::string_view key, float* out, size_t n) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::ARRAY || o.via.array.size != n)
    f.fail(key, "an array of " + std::to_string(n) + " numbers");
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const msgpack::object& e = o.via.array.ptr[i];
    if (!io::is_number(e)) f.fail(key, "an array of numbers (element " + std::to_string(i) + " is not)");
    const double v = io::as_number(e);
    if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX))
      f.fail(key, "finite float32 numbers (element " + std::to_string(i) + " is not)");
    out[i] = static_cast<float>(v);
  }
}

}  // namespace wh::nn
