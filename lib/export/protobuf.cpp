// The protobuf wire encoder: keys, varints, fixed 32-bit floats and length-delimited fields.
#include "export/protobuf.hpp"

#include <cstring>

namespace wh::exporter {

void ProtoWriter::varint(uint64_t value) {
  while (value >= 0x80) {
    out_.push_back(static_cast<char>((value & 0x7f) | 0x80));
    value >>= 7;
  }
  out_.push_back(static_cast<char>(value));
}

void ProtoWriter::key(int field, int wire_type) {
  varint((static_cast<uint64_t>(field) << 3) | static_cast<uint64_t>(wire_type));
}

void ProtoWriter::varint_field(int field, uint64_t value) {
  key(field, 0);
  varint(value);
}

void ProtoWriter::float_field(int field, float value) {
  key(field, 5);
  append_float_le(out_, value);
}

void ProtoWriter::bytes_field(int field, std::string_view bytes) {
  key(field, 2);
  varint(bytes.size());
  out_.append(bytes.data(), bytes.size());
}

void append_float_le(std::string& out, float value) {
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

}  // namespace wh::exporter
