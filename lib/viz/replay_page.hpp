// The replay page: one self-contained HTML file that plays a Replay, three.js inlined so it needs nothing else.
#pragma once
#include <string>

#include "viz/replay.hpp"

namespace wh::viz {

// The whole page. Deterministic: the same replay and three.js give the same bytes.
std::string replay_html(const Replay& r, const std::string& three_js);

// read_replay, then the page written atomically to o.output.
void write_replay(const ReplayOptions& o);

}  // namespace wh::viz
