// frame_time.hpp — the times frei0r hosts give a filter instead of frame
// indices (docs/frei0r.md, "How frames are found"). The plugin records them in
// pass 1 and finds frames by them in pass 2 (find_frame); the filter only
// decides which times are usable and which are the same frame.
#pragma once

#include <algorithm>
#include <cmath>

namespace aerostab::frei0r {

// Two times are the same frame when they differ by less than this (the host's
// unit: ms or s; real frame intervals are >= 1e-3 s even at 1000 fps).
inline bool same_time(double a, double b) { return std::fabs(a - b) <= 1e-7 * std::max(1.0, std::fabs(a)); }

// A time a host could mean. ffmpeg 5.1's vf_frei0r passes AV_NOPTS_VALUE x
// time base x 1000 (about -3e20) for every frame whose row padding differs
// from its output buffer's, which is most widths (320, 640, 1280 and 1920
// are fine; 160, 352, 720, 854 are not); GStreamer's GST_CLOCK_TIME_NONE
// would be 1.8e10 s. Frames without a usable time are numbered in arrival
// order instead (the host then must not repeat frames, which ffmpeg does not).
inline bool usable_time(double t) { return std::isfinite(t) && std::fabs(t) < 1e10; }

}  // namespace aerostab::frei0r
