// Records (lib/io/record): a Map packs its keys in insertion order and reads back through Fields field by field;
// every bad field fails with one line naming the record's context, the field and what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "io/record.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::io;

TEST(IoRecord, MapPacksKeysInInsertionOrderWithExactBytes) {
  Map m;
  m.put("b", 1).put("a", "x");
  EXPECT_EQ(m.size(), 2u);
  // fixmap of 2, "b" -> 1, "a" -> "x".
  EXPECT_EQ(m.bytes(), std::string("\x82\xa1" "b\x01\xa1" "a\xa1x", 8));
  // A copy has the same bytes and grows on its own.
  Map c = m;
  c.put("c", true);
  EXPECT_EQ(m.bytes().size(), 8u);
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c.bytes().substr(1, 7), m.bytes().substr(1, 7));
  EXPECT_EQ(static_cast<unsigned char>(c.bytes()[0]), 0x83u);
  Map assigned;
  assigned.put("z", 0);
  assigned = c;
  EXPECT_EQ(assigned.bytes(), c.bytes());
}

TEST(IoRecord, EveryKindOfFieldRoundTrips) {
  Map inner;
  inner.put("k", 7);
  Map row0, row1;
  row0.put("i", 0);
  row1.put("i", 1);
  Map m;
  m.put("int", -5).put("big", uint64_t{1} << 40).put("float", 0.25f).put("double", 1.5).put("yes", true);
  m.put("name", std::string("wheely")).put("view", std::string_view("sv")).put("numbers", std::vector<double>{1, 2.5, -3});
  m.put("xyz", std::array<double, 3>{0.1, 0.2, 0.3}).put("inner", inner).put("rows", std::vector<Map>{row0, row1});
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  Fields f(oh.get(), "rec");
  EXPECT_TRUE(f.has("int"));
  EXPECT_FALSE(f.has("missing"));
  EXPECT_EQ(f.find("missing"), nullptr);
  EXPECT_EQ(f.integer("int"), -5);
  EXPECT_EQ(f.integer("big"), int64_t{1} << 40);
  EXPECT_EQ(f.number("int"), -5.0);
  EXPECT_EQ(f.number("float"), 0.25);
  EXPECT_EQ(f.number("double"), 1.5);
  EXPECT_TRUE(f.boolean("yes"));
  EXPECT_EQ(f.string("name"), "wheely");
  EXPECT_EQ(f.string("view"), "sv");
  EXPECT_EQ(f.numbers("numbers"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_EQ(f.floats("numbers", 3), (std::vector<float>{1.f, 2.5f, -3.f}));
  EXPECT_EQ(f.vec3("xyz"), (std::array<double, 3>{0.1, 0.2, 0.3}));
  const Fields in = f.map("inner");
  EXPECT_EQ(in.integer("k"), 7);
  EXPECT_EQ(in.context(), "rec: inner");
  const std::vector<Fields> rows = f.maps("rows");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].integer("i"), 1);
  EXPECT_EQ(rows[1].context(), "rec: rows[1]");
}

TEST(IoRecord, BadFieldsNameTheRecordTheFieldAndWhatWasExpected) {
  Map m;
  m.put("s", "text").put("n", 3).put("x", 2.5).put("nan", std::nan("")).put("arr", std::vector<double>{1, 2});
  m.put("huge", std::numeric_limits<uint64_t>::max()).put("notmaps", std::vector<int>{1});
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  Fields f(oh.get(), "f.mp: byte 9");
  EXPECT_EQ(test::error_of([&] { f.get("absent"); }), "f.mp: byte 9: field 'absent': expected to be present");
  EXPECT_EQ(test::error_of([&] { f.number("s"); }), "f.mp: byte 9: field 's': expected a number");
  EXPECT_EQ(test::error_of([&] { f.number("nan"); }), "f.mp: byte 9: field 'nan': expected a finite number");
  EXPECT_EQ(test::error_of([&] { f.integer("x"); }), "f.mp: byte 9: field 'x': expected an integer");
  EXPECT_EQ(test::error_of([&] { f.integer("huge"); }), "f.mp: byte 9: field 'huge': expected an integer below 2^63");
  EXPECT_EQ(test::error_of([&] { f.boolean("n"); }), "f.mp: byte 9: field 'n': expected a boolean");
  EXPECT_EQ(test::error_of([&] { f.string("n"); }), "f.mp: byte 9: field 'n': expected a string");
  EXPECT_EQ(test::error_of([&] { f.numbers("n"); }), "f.mp: byte 9: field 'n': expected an array of numbers");
  EXPECT_EQ(test::error_of([&] { f.vec3("arr"); }), "f.mp: byte 9: field 'arr': expected an array of 3 numbers");
  EXPECT_EQ(test::error_of([&] { f.map("n"); }), "f.mp: byte 9: field 'n': expected a map");
  EXPECT_EQ(test::error_of([&] { f.maps("n"); }), "f.mp: byte 9: field 'n': expected an array of maps");
  EXPECT_EQ(test::error_of([&] { f.maps("notmaps"); }),
            "f.mp: byte 9: field 'notmaps': expected an array of maps (element 0 is not)");
  EXPECT_EQ(test::error_of([&] { f.fail("n", "something else"); }), "f.mp: byte 9: field 'n': expected something else");
}

TEST(IoRecord, ArraysWithABadElementNameTheElement) {
  msgpack::sbuffer buf;
  msgpack::packer<msgpack::sbuffer> pk(buf);
  pk.pack_map(2);
  pk.pack(std::string("a"));
  pk.pack_array(3);
  pk.pack(1.0);
  pk.pack(2.0);
  pk.pack(std::string("three"));
  pk.pack(std::string("b"));
  pk.pack_array(2);
  pk.pack(1.0);
  pk.pack(std::numeric_limits<double>::infinity());
  msgpack::object_handle oh = msgpack::unpack(buf.data(), buf.size());
  Fields f(oh.get(), "rec");
  EXPECT_EQ(test::error_of([&] { f.numbers("a"); }), "rec: field 'a': expected an array of numbers (element 2 is not)");
  EXPECT_EQ(test::error_of([&] { f.floats("b"); }), "rec: field 'b': expected finite numbers (element 1 is not)");
}

TEST(IoRecord, ARecordThatIsNoMapIsRefused) {
  msgpack::object_handle oh = msgpack::unpack("\x05", 1);
  EXPECT_EQ(test::error_of([&] { Fields f(oh.get(), "in.mp: record 2"); }), "in.mp: record 2: expected a map");
}

TEST(IoRecord, NumbersAreIntegersAndFloatsOnly) {
  msgpack::zone z;
  EXPECT_TRUE(is_number(msgpack::object(3, z)));
  EXPECT_TRUE(is_number(msgpack::object(-3, z)));
  EXPECT_TRUE(is_number(msgpack::object(0.5, z)));
  EXPECT_FALSE(is_number(msgpack::object(true, z)));
  EXPECT_FALSE(is_number(msgpack::object(std::string("1"), z)));
  EXPECT_EQ(as_number(msgpack::object(-3, z)), -3.0);
  EXPECT_EQ(as_number(msgpack::object(0.5, z)), 0.5);
  EXPECT_TRUE(std::isnan(as_number(msgpack::object(true, z))));
}
