// region_building.hpp — step 3 of moving_objects.hpp: from the moving
// candidates of a frame to its regions. Candidates are clustered
// (region_clustering.hpp); a cluster with >= min_points candidates, or one
// candidate steady over >= single_point_frames scoring >= single_point_score,
// is a region, its box the union of squares of side keypoint_extent x
// keypoint size (at least min_box); regions up to refine_max_size are refined
// by the frame difference (frame_difference.hpp), and a lone keypoint stays
// only where it confirms it. Regions that touch (within merge_gap), or
// fragments of one large object (fragment_gap_ratio, fragment_gap_max),
// moving alike, are merged.
#pragma once

#include <vector>

#include "aerostab/frame_difference.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/residual_scoring.hpp"

namespace aerostab {

std::vector<ObjectDetection> build_regions(const MovingObjectParams& p, const Correspondences& m, const Features& cur,
                                           const ResidualScores& scores, const FrameHistory& history);

}  // namespace aerostab
