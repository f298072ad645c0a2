// The fixed parts of the replay page: its style, markup and script (the data and three.js are added around them).
#pragma once

namespace wh::viz {

// The page's CSS.
const char* page_style();
// A first script that records any later script error on <html data-errors>, so a headless check can read it.
const char* page_error_trap();
// The canvas, the controls and the probe element the script reports the drawn frame on.
const char* page_body();
// The player: builds the scene from the data block with three.js, plays it, and answers #frame=N.
const char* page_script();

}  // namespace wh::viz
