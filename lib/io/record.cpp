// Records as msgpack maps: building them, and reading their fields with errors naming record and field.
#include "io/record.hpp"

#include <cmath>

#include "core/error.hpp"

namespace wh::io {

Map& Map::put(std::string_view key, std::string_view value) {
  packer_.pack_str(static_cast<uint32_t>(key.size()));
  packer_.pack_str_body(key.data(), static_cast<uint32_t>(key.size()));
  packer_.pack_str(static_cast<uint32_t>(value.size()));
  packer_.pack_str_body(value.data(), static_cast<uint32_t>(value.size()));
  ++count_;
  return *this;
}

Map& Map::put(std::string_view key, const Map& value) {
  packer_.pack_str(static_cast<uint32_t>(key.size()));
  packer_.pack_str_body(key.data(), static_cast<uint32_t>(key.size()));
  value.pack_into(body_);
  ++count_;
  return *this;
}

Map& Map::put(std::string_view key, const std::vector<Map>& values) {
  packer_.pack_str(static_cast<uint32_t>(key.size()));
  packer_.pack_str_body(key.data(), static_cast<uint32_t>(key.size()));
  packer_.pack_array(static_cast<uint32_t>(values.size()));
  for (const Map& m : values) m.pack_into(body_);
  ++count_;
  return *this;
}

void Map::pack_into(msgpack::sbuffer& out) const {
  msgpack::packer<msgpack::sbuffer> pk(out);
  pk.pack_map(count_);
  out.write(body_.data(), body_.size());
}

std::string Map::bytes() const {
  msgpack::sbuffer out;
  pack_into(out);
  return std::string(out.data(), out.size());
}

bool is_number(const msgpack::object& o) {
  return o.type == msgpack::type::POSITIVE_INTEGER || o.type == msgpack::type::NEGATIVE_INTEGER ||
         o.type == msgpack::type::FLOAT32 || o.type == msgpack::type::FLOAT64;
}

double as_number(const msgpack::object& o) {
  switch (o.type) {
    case msgpack::type::POSITIVE_INTEGER: return static_cast<double>(o.via.u64);
    case msgpack::type::NEGATIVE_INTEGER: return static_cast<double>(o.via.i64);
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64: return o.via.f64;
    default: return std::nan("");
  }
}

Fields::Fields(const msgpack::object& obj, std::string context) : obj_(obj), context_(std::move(context)) {
  if (obj_.type != msgpack::type::MAP) throw Error(context_ + ": expected a map");
}

const msgpack::object* Fields::find(std::string_view key) const {
  const auto& m = obj_.via.map;
  for (uint32_t i = 0; i < m.size; ++i) {
    const msgpack::object& k = m.ptr[i].key;
    if (k.type == msgpack::type::STR && std::string_view(k.via.str.ptr, k.via.str.size) == key) return &m.ptr[i].val;
  }
  return nullptr;
}

bool Fields::has(std::string_view key) const { return find(key) != nullptr; }

void Fields::fail(std::string_view key, std::string_view expected) const {
  throw Error(context_ + ": field '" + std::string(key) + "': expected " + std::string(expected));
}

const msgpack::object& Fields::get(std::string_view key) const {
  const msgpack::object* o = find(key);
  if (!o) fail(key, "to be present");
  return *o;
}

double Fields::number(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (!is_number(o)) fail(key, "a number");
  double v = as_number(o);
  if (!std::isfinite(v)) fail(key, "a finite number");
  return v;
}

int64_t Fields::integer(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type == msgpack::type::POSITIVE_INTEGER) {
    if (o.via.u64 > static_cast<uint64_t>(INT64_MAX)) fail(key, "an integer below 2^63");
    return static_cast<int64_t>(o.via.u64);
  }
  if (o.type == msgpack::type::NEGATIVE_INTEGER) return o.via.i64;
  fail(key, "an integer");
}

bool Fields::boolean(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type != msgpack::type::BOOLEAN) fail(key, "a boolean");
  return o.via.boolean;
}

std::string Fields::string(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type != msgpack::type::STR) fail(key, "a string");
  return std::string(o.via.str.ptr, o.via.str.size);
}

namespace {

// The array under key, checked to hold n elements when n is given (the message saying how many it has, if asked).
const msgpack::object_array& number_array(const Fields& f, std::string_view key, std::optional<size_t> n,
                                          bool say_count) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::ARRAY) f.fail(key, "an array of numbers");
  const auto& a = o.via.array;
  if (n && a.size != *n)
    f.fail(key,
           "an array of " + std::to_string(*n) + " numbers" + (say_count ? ", got " + std::to_string(a.size) : ""));
  return a;
}

// Element i of an array of numbers, finite.
double number_at(const Fields& f, std::string_view key, const msgpack::object_array& a, uint32_t i) {
  if (!is_number(a.ptr[i])) f.fail(key, "an array of numbers (element " + std::to_string(i) + " is not)");
  const double v = as_number(a.ptr[i]);
  if (!std::isfinite(v)) f.fail(key, "finite numbers (element " + std::to_string(i) + " is not)");
  return v;
}

}  // namespace

std::vector<double> Fields::numbers(std::string_view key, std::optional<size_t> expected_size) const {
  const msgpack::object_array& a = number_array(*this, key, expected_size, false);
  std::vector<double> out(a.size);
  for (uint32_t i = 0; i < a.size; ++i) out[i] = number_at(*this, key, a, i);
  return out;
}

void Fields::numbers_into(std::string_view key, size_t n, double* out) const {
  const msgpack::object_array& a = number_array(*this, key, n, true);
  for (uint32_t i = 0; i < a.size; ++i) out[i] = number_at(*this, key, a, i);
}

std::vector<std::string> Fields::strings(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type != msgpack::type::ARRAY) fail(key, "an array of strings");
  std::vector<std::string> out;
  out.reserve(o.via.array.size);
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const msgpack::object& e = o.via.array.ptr[i];
    if (e.type != msgpack::type::STR) fail(key, "an array of strings (element " + std::to_string(i) + " is not)");
    out.emplace_back(e.via.str.ptr, e.via.str.size);
  }
  return out;
}

std::vector<float> Fields::floats(std::string_view key, std::optional<size_t> expected_size) const {
  std::vector<double> d = numbers(key, expected_size);
  return std::vector<float>(d.begin(), d.end());
}

std::array<double, 3> Fields::vec3(std::string_view key) const {
  std::vector<double> v = numbers(key, 3);
  return {v[0], v[1], v[2]};
}

Fields Fields::map(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type != msgpack::type::MAP) fail(key, "a map");
  return Fields(o, context_ + ": " + std::string(key));
}

std::vector<Fields> Fields::maps(std::string_view key) const {
  const msgpack::object& o = get(key);
  if (o.type != msgpack::type::ARRAY) fail(key, "an array of maps");
  std::vector<Fields> out;
  out.reserve(o.via.array.size);
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    if (o.via.array.ptr[i].type != msgpack::type::MAP) fail(key, "an array of maps (element " + std::to_string(i) + " is not)");
    out.emplace_back(o.via.array.ptr[i], context_ + ": " + std::string(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

}  // namespace wh::io
