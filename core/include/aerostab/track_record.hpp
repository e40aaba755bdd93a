// track_record.hpp — what the tracker keeps of a track's frames: the points
// it reports, and a track that has ended (input of offline stitching).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace aerostab {

struct TrackPoint {
    int64_t frame = 0;
    cv::Rect2d box;          // analysis px of that frame
    double confidence = 0.0;
    bool measured = false;   // false: coasted (the prediction)
};

struct FinishedTrack {
    int id = 0;
    std::vector<TrackPoint> points;  // consecutive frames, first and last measured
};

// A confirmed track that ended (last point measured), before finish().
struct EndedTrack {
    int id = 0, key = 0;
    std::optional<int> absorbed_by;  // key of the track that took it over as its duplicate or fragment
    std::vector<TrackPoint> points;
    std::vector<cv::Point2d> ground;  // box centre over the ground, per point
};

// One reported track's measured frames and their positions over the ground.
using MeasuredPath = std::vector<std::pair<int64_t, cv::Point2d>>;

}  // namespace aerostab
