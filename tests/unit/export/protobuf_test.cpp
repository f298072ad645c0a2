// The protobuf wire encoder (lib/export/protobuf): the encodings protobuf's own documentation gives, negative
// varints in ten bytes, little-endian floats and nested messages.
#include <gtest/gtest.h>

#include <string>

#include "export/protobuf.hpp"

using namespace wh::exporter;

namespace {
std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int c : b) s.push_back(static_cast<char>(c));
  return s;
}
}  // namespace

TEST(ExportProtobuf, EncodesTheDocumentedExamples) {
  ProtoWriter m;
  m.varint_field(1, 150);  // protobuf's "Test1 { a: 150 }"
  EXPECT_EQ(m.bytes(), bytes({0x08, 0x96, 0x01}));
  ProtoWriter s;
  s.bytes_field(2, "testing");  // "Test2 { b: \"testing\" }"
  EXPECT_EQ(s.bytes(), bytes({0x12, 0x07, 't', 'e', 's', 't', 'i', 'n', 'g'}));
  ProtoWriter outer;
  outer.message_field(3, m);  // "Test3 { c: { a: 150 } }"
  EXPECT_EQ(outer.bytes(), bytes({0x1a, 0x03, 0x08, 0x96, 0x01}));
}

TEST(ExportProtobuf, NegativeIntegersTakeTenBytesAndFloatsFourLittleEndian) {
  ProtoWriter m;
  m.int_field(1, -1);
  EXPECT_EQ(m.bytes(), bytes({0x08, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01}));
  ProtoWriter f;
  f.float_field(2, 1.0f);  // 0x3f800000, field 2, wire type 5
  EXPECT_EQ(f.bytes(), bytes({0x15, 0x00, 0x00, 0x80, 0x3f}));
  ProtoWriter big;
  big.varint_field(20, 300);  // a key past one byte: (20 << 3) = 160
  EXPECT_EQ(big.bytes(), bytes({0xa0, 0x01, 0xac, 0x02}));
}
