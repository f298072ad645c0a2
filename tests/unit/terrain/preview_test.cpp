// The preview PNG: a decoder (zlib for the deflate stream) checks every chunk and reads back the pixels.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "terrain/preview.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"
#include "../test_support.hpp"

using namespace wh::terrain;
using terrain_test::grid_of;
using terrain_test::shipped_levels;

namespace {

using wh::test::be32;

const uint8_t* bytes(const std::string& s, size_t at = 0) { return reinterpret_cast<const uint8_t*>(s.data() + at); }

// A decoded image: RGB rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  Rgb at(int col, int row) const {
    size_t o = (static_cast<size_t>(row) * static_cast<size_t>(width) + static_cast<size_t>(col)) * 3;
    return {rgb[o], rgb[o + 1], rgb[o + 2]};
  }
};

// Decode a PNG, checking every structural rule and checksum on the way (zlib checks the stream's own).
Image decode(const std::string& png) {
  Image img;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  size_t pos = 8;
  std::string idat;
  bool seen_end = false;
  while (pos + 12 <= png.size()) {
    uint32_t len = be32(png, pos);
    std::string type = png.substr(pos + 4, 4);
    EXPECT_LE(pos + 12 + len, png.size());
    uint32_t crc = be32(png, pos + 8 + len);
    EXPECT_EQ(crc, ::crc32(0, bytes(png, pos + 4), len + 4)) << "chunk " << type;
    std::string data = png.substr(pos + 8, len);
    if (type == "IHDR") {
      EXPECT_EQ(len, 13u);
      img.width = static_cast<int>(be32(data, 0));
      img.height = static_cast<int>(be32(data, 4));
      EXPECT_EQ(data.substr(8), std::string("\x08\x02\x00\x00\x00", 5));
    } else if (type == "IDAT") {
      idat += data;
    } else if (type == "IEND") {
      seen_end = true;
    }
    pos += 12 + len;
  }
  EXPECT_TRUE(seen_end);
  EXPECT_EQ(pos, png.size());
  // zlib: CMF/FLG naming deflate with a valid check; uncompress verifies the blocks and the Adler-32 trailer.
  EXPECT_EQ(uint8_t(idat[0]) & 0x0f, 8) << "deflate";
  EXPECT_EQ((uint8_t(idat[0]) * 256 + uint8_t(idat[1])) % 31, 0);
  uLongf raw_size = static_cast<uLongf>(img.width * 3 + 1) * static_cast<uLongf>(img.height);
  std::string raw(raw_size, '\0');
  EXPECT_EQ(::uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size, bytes(idat), static_cast<uLong>(idat.size())), Z_OK);
  raw.resize(raw_size);
  const size_t stride = static_cast<size_t>(img.width) * 3;
  EXPECT_EQ(raw.size(), (stride + 1) * static_cast<size_t>(img.height));
  for (int r = 0; r < img.height; ++r) {
    EXPECT_EQ(raw[static_cast<size_t>(r) * (stride + 1)], '\0') << "filter none";
    img.rgb.insert(img.rgb.end(), raw.begin() + static_cast<long>(r * (stride + 1) + 1),
                   raw.begin() + static_cast<long>((r + 1) * (stride + 1)));
  }
  return img;
}

}  // namespace

TEST(TerrainPreview, StairsTileDecodesToTheRightPixels) {
  std::string dir = wh::test::temp_dir("preview_test");
  std::string path = dir + "/p.png";
  TerrainSet set = generate_grid(grid_of(Type::Stairs, Direction::Up, 1, 1), shipped_levels());
  write_preview(set, path);
  Image img = decode(wh::test::read_file(path));
  ASSERT_EQ(img.width, 100);  // 10 m at 0.1 m per pixel
  ASSERT_EQ(img.height, 100);
  auto pixel = [&](double x, double y) { return img.at(static_cast<int>(x / 0.1), static_cast<int>((10.0 - y) / 0.1)); };
  EXPECT_EQ(pixel(0.55, 2.05), height_colour(0.0)) << "spawn strip: the lowest ground";
  EXPECT_EQ(pixel(9.55, 2.05), height_colour(1.0)) << "end strip: the highest ground";
  EXPECT_EQ(pixel(4.55, 2.05), height_colour(4.0 / 8.0)) << "tread 4 of 8";
  EXPECT_EQ(pixel(9.55, 5.05), kPreviewGoal);
  EXPECT_EQ(img.at(0, 50), kPreviewBorder);
  EXPECT_EQ(img.at(99, 50), kPreviewBorder);
  EXPECT_EQ(img.at(50, 0), kPreviewBorder);
  EXPECT_NE(height_colour(0.0), height_colour(1.0));
  // Atomic: nothing but the final file is left in the directory.
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);

  // Compressed: a stairs tile's 30 KB of pixels take a small fraction of that.
  EXPECT_LT(std::filesystem::file_size(path), 3000u);

  // A larger, noisier image at a coarser pixel size.
  TerrainSet grid = generate_grid(grid_of(Type::Rough, Direction::Up, 3, 4), shipped_levels());
  write_preview(grid, path, 0.2);
  Image big = decode(wh::test::read_file(path));
  EXPECT_EQ(big.width, 200);
  EXPECT_EQ(big.height, 150);
  EXPECT_THROW(write_preview(grid, dir + "/missing/p.png"), wh::Error);
  EXPECT_THROW(write_preview(grid, path, 0.0), wh::UsageError);
  std::filesystem::remove_all(dir);
}
