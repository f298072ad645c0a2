// Limits on the size of what one run may be given, stated once: past them a run could not start or would not end.
#pragma once
#include <cstddef>

namespace wh {

// Threads a program starts at most: more than the cores of any machine we run on, few enough to start.
inline constexpr int kMaxThreads = 256;
// Links in a URDF: a legged robot has tens; the loader recurses once per link.
inline constexpr size_t kMaxUrdfLinks = 1000;
// Nesting of XML elements in a URDF: a robot file nests about 5 deep (robot, link, collision, geometry, box);
// TinyXML parses and frees elements recursively and overflowed the stack at about 10,000.
inline constexpr int kMaxUrdfDepth = 100;
// The physical range of a URDF (docs/formats.md): generous for any real robot and well inside what ODE steps
// without aborting (a link of 1e200 kg, a 1e4 m box on a leg or a 1e308 m joint origin aborted it). A link's
// mass, kg; each inertia value, kg m^2 (the largest mass spread over the largest size); every length (a shape's
// size, a mesh vertex, an origin's offset, a prismatic joint's travel), m.
inline constexpr double kMaxUrdfMass = 1e4;
inline constexpr double kMaxUrdfInertia = 1e8;
inline constexpr double kMaxUrdfLength = 100;
// The lightest moving body (its links merged), kg, and its smallest principal moment of inertia, kg m^2: a
// milligram; bodies of 1e-12 kg or moments of 1e-18 kg m^2 made ODE abort.
inline constexpr double kMinUrdfBodyMass = 1e-6;
inline constexpr double kMinUrdfBodyInertia = 1e-12;

// Boxes in one terrain stream (stairs, flat tiles and course segments): at 200,000 one training iteration took
// 52 s, as every box is a geom the robots' contacts are tested against.
inline constexpr size_t kMaxTerrainBoxes = 100'000;

// An episode's length, s (rollout and moe-run, as ppo-train's task setting): an hour, 180,000 control steps. Every
// other span of an episode in seconds (a history window's spacing, the mixture's selection period, dwell and
// blend) is bounded by it too, so that each converts to a count of control steps without overflow.
inline constexpr double kMaxEpisodeSeconds = 3600;
// A history window, s: the selector reads 5 s; every episode holds its window whole (1e6 s took 15.6 GB).
inline constexpr double kMaxHistorySeconds = 60;
// Episodes on each tile of one evaluation: 100,000 on one tile of 60 s episodes is 70 days of robot time.
inline constexpr int kMaxEpisodesPerTile = 100'000;

// Training iterations in one run (-n, and a checkpoint's count): about four months at a second an iteration.
inline constexpr long long kMaxIterations = 10'000'000;

}  // namespace wh
