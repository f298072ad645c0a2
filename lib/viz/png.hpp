// A PNG encoder for 8-bit RGB images (zlib's deflate): what the terrain previews are written with.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace wh::viz::png {

// A complete PNG file: 8-bit RGB, rows top to bottom, rgb.size() == 3 * width * height; Error otherwise.
std::string encode_rgb(int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace wh::viz::png
