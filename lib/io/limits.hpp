// Limits on the size of what one run may be given, stated once: past them a run could not start or would not end.
#pragma once
#include <cstddef>

namespace wh::io {

// Threads a program starts at most: more than the cores of any machine we run on, few enough to start.
inline constexpr int kMaxThreads = 256;
// Links in a URDF: a legged robot has tens; the loader recurses once per link.
inline constexpr size_t kMaxUrdfLinks = 1000;

// Boxes in one terrain stream (stairs, flat tiles and course segments): at 200,000 one training iteration took
// 52 s, as every box is a geom the robots' contacts are tested against.
inline constexpr size_t kMaxTerrainBoxes = 100'000;

// Training iterations in one run (-n, and a checkpoint's count): about four months at a second an iteration.
inline constexpr long long kMaxIterations = 10'000'000;

}  // namespace wh::io
