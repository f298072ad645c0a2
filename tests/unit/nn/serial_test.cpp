// The checked readers of network records (lib/nn/serial): sizes in [1, max], size lists of bounded length and
// exactly n finite float32 numbers; anything else fails naming the record and field.
#include <gtest/gtest.h>

#include <cfloat>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "io/record.hpp"
#include "nn/serial.hpp"
#include "../test_support.hpp"

using namespace wh;

TEST(NnSerial, SizesInRangeAndErrorsNamingTheField) {
  io::Map m;
  m.put("one", 1).put("max", 64).put("zero", 0).put("over", 65).put("neg", -2).put("half", 1.5);
  m.put("sizes", std::vector<int>{3, 64}).put("bad_sizes", std::vector<int>{3, 0}).put("long", std::vector<int>{1, 2, 3});
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  io::Fields f(oh.get(), "net");
  EXPECT_EQ(nn::read_size(f, "one", 64), 1);
  EXPECT_EQ(nn::read_size(f, "max", 64), 64);
  for (const char* key : {"zero", "over", "neg", "half"})
    EXPECT_EQ(test::error_of([&] { nn::read_size(f, key, 64); }),
              std::string("net: field '") + key + "': expected an integer from 1 to 64");
  EXPECT_EQ(nn::read_sizes(f, "sizes", 64, 2), (std::vector<int>{3, 64}));
  EXPECT_EQ(test::error_of([&] { nn::read_sizes(f, "bad_sizes", 64, 2); }),
            "net: field 'bad_sizes': expected an array of at most 2 integers from 1 to 64");
  EXPECT_EQ(test::error_of([&] { nn::read_sizes(f, "long", 64, 2); }),
            "net: field 'long': expected an array of at most 2 integers from 1 to 64");
  EXPECT_EQ(test::error_of([&] { nn::read_sizes(f, "one", 64, 2); }),
            "net: field 'one': expected an array of at most 2 integers from 1 to 64");
}

TEST(NnSerial, FloatsExactlyNFiniteFloat32) {
  io::Map m;
  m.put("w", std::vector<double>{0.5, -2, 3}).put("inf", std::vector<double>{1, HUGE_VAL});
  m.put("wide", std::vector<double>{1, 2.0 * FLT_MAX}).put("text", std::vector<std::string>{"a"});
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  io::Fields f(oh.get(), "net");
  float out[3] = {9, 9, 9};
  nn::read_floats_into(f, "w", out, 3);
  EXPECT_EQ(out[0], 0.5f);
  EXPECT_EQ(out[1], -2.f);
  EXPECT_EQ(out[2], 3.f);
  EXPECT_EQ(test::error_of([&] { nn::read_floats_into(f, "w", out, 2); }),
            "net: field 'w': expected an array of 2 numbers");
  EXPECT_EQ(test::error_of([&] { nn::read_floats_into(f, "inf", out, 2); }),
            "net: field 'inf': expected finite float32 numbers (element 1 is not)");
  EXPECT_EQ(test::error_of([&] { nn::read_floats_into(f, "wide", out, 2); }),
            "net: field 'wide': expected finite float32 numbers (element 1 is not)");
  EXPECT_EQ(test::error_of([&] { nn::read_floats_into(f, "text", out, 1); }),
            "net: field 'text': expected an array of numbers (element 0 is not)");
}
