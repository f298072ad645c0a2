// Protocol Buffers' wire format, written by hand: the little of it an ONNX file needs (varints, 32-bit floats,
// length-delimited bytes and nested messages), so that the exporter needs no protobuf library.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace wh::exporter {

// One message being written: fields are appended in the order given, as a protobuf encoder would.
class ProtoWriter {
 public:
  // A varint field (wire type 0): int32, int64, enums and booleans; a negative value takes ten bytes.
  void varint_field(int field, uint64_t value);
  void int_field(int field, int64_t value) { varint_field(field, static_cast<uint64_t>(value)); }
  // A 32-bit float field (wire type 5), little-endian.
  void float_field(int field, float value);
  // A length-delimited field (wire type 2): strings, bytes, packed arrays.
  void bytes_field(int field, std::string_view bytes);
  // A nested message, as a length-delimited field.
  void message_field(int field, const ProtoWriter& message) { bytes_field(field, message.bytes()); }
  const std::string& bytes() const { return out_; }

 private:
  void varint(uint64_t value);
  void key(int field, int wire_type);
  std::string out_;
};

// The four little-endian bytes of a float32, whatever the host's byte order.
void append_float_le(std::string& out, float value);

}  // namespace wh::exporter
