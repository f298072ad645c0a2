// The PNG encoder (lib/viz/png): the signature, IHDR's fields, every chunk's CRC, and the pixels back from IDAT
// (zlib inflates it; each row starts with filter 0); a pixel buffer of the wrong size is refused.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "viz/png.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

using wh::test::be32;

}  // namespace

TEST(VizPng, EncodesRgbPixelsAsAValidFile) {
  const int w = 3, h = 2;
  std::vector<uint8_t> rgb;
  for (int i = 0; i < w * h * 3; ++i) rgb.push_back(static_cast<uint8_t>(i * 13));
  const std::string png = viz::png::encode_rgb(w, h, rgb);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::vector<std::string> kinds;
  std::string idat;
  for (size_t at = 8; at < png.size();) {
    const uint32_t n = be32(png, at);
    const std::string kind = png.substr(at + 4, 4), data = png.substr(at + 8, n);
    const uint32_t crc = static_cast<uint32_t>(
        ::crc32(0, reinterpret_cast<const Bytef*>(png.data() + at + 4), static_cast<uInt>(n + 4)));
    EXPECT_EQ(be32(png, at + 8 + n), crc) << kind;
    kinds.push_back(kind);
    if (kind == "IHDR") {
      EXPECT_EQ(be32(data, 0), 3u);
      EXPECT_EQ(be32(data, 4), 2u);
      EXPECT_EQ(data.substr(8), std::string("\x08\x02\x00\x00\x00", 5));  // 8-bit RGB, no interlace
    }
    if (kind == "IDAT") idat += data;
    at += 12 + n;
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  std::string raw(static_cast<size_t>(h) * (1 + 3 * w), '\0');
  uLongf size = static_cast<uLongf>(raw.size());
  ASSERT_EQ(::uncompress(reinterpret_cast<Bytef*>(raw.data()), &size, reinterpret_cast<const Bytef*>(idat.data()),
                         static_cast<uLong>(idat.size())),
            Z_OK);
  ASSERT_EQ(size, raw.size());
  for (int y = 0; y < h; ++y) {
    EXPECT_EQ(raw[static_cast<size_t>(y) * (1 + 3 * w)], '\0');
    for (int i = 0; i < 3 * w; ++i)
      EXPECT_EQ(static_cast<uint8_t>(raw[static_cast<size_t>(y) * (1 + 3 * w) + 1 + static_cast<size_t>(i)]),
                rgb[static_cast<size_t>(y * 3 * w + i)]);
  }
}

TEST(VizPng, RefusesPixelsOfTheWrongSize) {
  EXPECT_THROW(viz::png::encode_rgb(2, 2, std::vector<uint8_t>(11)), Error);
  EXPECT_THROW(viz::png::encode_rgb(0, 1, {}), Error);
}
