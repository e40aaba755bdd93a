// backfill.hpp — MultiTracker::finish()'s last step (TrackerParams::backfill):
// detection lags an object's appearance (the clip's first frames, or
// entering the view), so a reported track with at least 8 measured frames is
// extended back in time over the ground, at the velocity of a least-squares
// fit to its first (up to 20) measured frames, for up to `backfill` frames:
// while the extrapolated centre is known to within a fifth of the box's
// shorter side (at least 0.75 px), the box stays inside the frame and off
// every other reported track (overlap of the smaller > 0.3). It must reach
// the clip's first frame or the edge of the view, else it gets none (an
// object does not appear out of nowhere).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/ground_map.hpp"
#include "aerostab/track_record.hpp"

namespace aerostab {

// measured[i]: the measured frames of out[i] over the ground. Nothing
// without a frame size or with backfill <= 0.
void backfill_tracks(std::vector<FinishedTrack>& out, const std::vector<MeasuredPath>& measured,
                     const GroundMap& ground, cv::Size frame_size, int backfill);

}  // namespace aerostab
