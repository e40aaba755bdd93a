// offline_stitching.hpp — MultiTracker::finish()'s first step: from the
// tracks that ended to the reportable ones (kalman_tracker.hpp, "Life of a
// track"):
//   * a track absorbed as another's fragment or duplicate that lived mostly
//     inside it (70 % of its frames) was that object all along: dropped;
//   * a track that starts at most stitch_gap frames after another ended,
//     where the other's ground velocity (over its last 10 frames) puts it
//     (within stitch_radius + 0.2 px per frame of gap), with box areas
//     within max_area_ratio, continues it under its id; links are taken
//     cheapest first (distance over tolerance, plus 0.01 per frame of gap),
//     one per end, no cycles; the gap is filled with boxes interpolated over
//     the ground (confidence 0.3, not measured);
//   * a joined track that travels less than min_travel over the ground is
//     stationary: not reported.
#pragma once

#include <vector>

#include "aerostab/ground_map.hpp"
#include "aerostab/kalman_tracker.hpp"
#include "aerostab/track_record.hpp"

namespace aerostab {

// The reportable tracks in the order of their first frames, and per track
// its measured frames over the ground (`measured`, for the backfill).
std::vector<FinishedTrack> stitch_tracks(std::vector<EndedTrack> ended, const GroundMap& ground,
                                         const TrackerParams& p, std::vector<MeasuredPath>& measured);

}  // namespace aerostab
