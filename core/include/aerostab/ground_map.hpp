// ground_map.hpp — the "ground": the coordinates of the first tracked frame,
// into which the camera motions carry every frame's pixels. Tracks are
// compared over the ground (travel, stitching, backfill), where a parked car
// stands still however the camera moves.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace aerostab {

class GroundMap {
public:
    // Start of `frame`: prev_to_cur is the camera motion from the frame
    // before (pixels); without a known motion the frame keeps the map of the
    // one before.
    void advance(int64_t frame, const cv::Matx33d& prev_to_cur, bool motion_known);
    // A pixel of the current frame over the ground.
    cv::Point2d from_current(cv::Point2d p) const;
    // A pixel of `frame` over the ground and back (frames outside the known
    // span take the nearest known one; needs one advance()).
    cv::Point2d to_ground(int64_t frame, cv::Point2d p) const;
    cv::Point2d from_ground(int64_t frame, cv::Point2d g) const;
    bool started() const { return first_frame_ >= 0; }
    int64_t first_frame() const { return first_frame_; }
    size_t frames() const { return ground_from_frame_.size(); }  // from first_frame() on

private:
    int64_t first_frame_ = -1;  // -1: no frame yet (started())
    std::vector<cv::Matx33d> ground_from_frame_;  // per frame since first_frame_
    cv::Matx33d ground_from_cur_ = cv::Matx33d::eye();
};

// Ground distance between the start and the end of a measured path: the
// means of its first and last (up to 5, a third of them at most) positions,
// so that jitter of the boxes does not count as travel.
double ground_travel(const std::vector<cv::Point2d>& measured_ground);

}  // namespace aerostab
