// Top-view previews of terrain: the preview's colours (write_preview, in terrain.hpp, draws with them).
#pragma once
#include <array>
#include <cstdint>

namespace wh::terrain {

using Rgb = std::array<uint8_t, 3>;
inline constexpr Rgb kPreviewBorder{25, 25, 25};   // tile and segment borders
inline constexpr Rgb kPreviewGoal{230, 20, 40};    // goal discs
inline constexpr Rgb kPreviewEmpty{255, 255, 255}; // no ground under the pixel
// The colour ramp for a relative height t in [0, 1] (0 lowest, 1 highest).
Rgb height_colour(double t);

}  // namespace wh::terrain
