// Top-view previews of terrain: a PNG encoder (8-bit RGB, zlib's deflate) and the preview's colours.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace wh::terrain {

namespace png {
// A complete PNG file: 8-bit RGB, rows top to bottom, rgb.size() == 3 * width * height.
std::string encode_rgb(int width, int height, const std::vector<uint8_t>& rgb);
}  // namespace png

using Rgb = std::array<uint8_t, 3>;
inline constexpr Rgb kPreviewBorder{25, 25, 25};   // tile and segment borders
inline constexpr Rgb kPreviewGoal{230, 20, 40};    // goal discs
inline constexpr Rgb kPreviewEmpty{255, 255, 255}; // no ground under the pixel
// The colour ramp for a relative height t in [0, 1] (0 lowest, 1 highest).
Rgb height_colour(double t);

}  // namespace wh::terrain
