// point_tracker.hpp — correspondences between consecutive frames by tracking
// points with pyramidal Lucas-Kanade (OpenCV calcOpticalFlowPyrLK) instead of
// detecting and matching descriptors in every frame.
//
// Why: SIFT detection plus description is about 55 ms of CPU per frame at
// the analysis width (480), LK of a few hundred points about 5 ms, and the
// tracked positions are as precise. The points live on: each frame's
// survivors keep their order (the moving-object detector follows keypoints
// by index), and new corners fill the grid cells that lost theirs.
// The analyzer falls back to descriptor matching when tracking loses the
// frame (a jump LK cannot follow, a bridge over blank frames).
#pragma once

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/feature_detector.hpp"
#include "aerostab/matcher.hpp"

namespace aerostab {

struct PointTrackerParams {
    int points = 1500;          // points tracked per frame, spread over the grid
    int grid_cols = 8;          // cells across for the spread (rows follow the aspect ratio)
    // LK window side, analysis px. A car of an oblique view is about 9 x 6 px
    // at 480 px, smaller than an 11 px window, which then tracks the road
    // around it too; 7 finds more movers on flat and depth scenes alike
    // (README, "tracking").
    int window = 7;
    int levels = 3;             // pyramid levels above the base (handles ~60 px per frame with the prediction)
    double max_fb_error = 0.7;  // forward-backward disagreement (px) above which a track is dropped
    double min_distance = 3.0;  // a new corner this close to a tracked point adds nothing
    // Weakest corner kept (the structure tensor's smaller eigenvalue as
    // OpenCV scales it). GFTT's own threshold is relative to the frame's
    // strongest corner, so a blurred or blank frame would still give
    // "corners"; on aero1 at 480 px the corners' median is 2.7e-3, at 1/5 of
    // the contrast 1.1e-4, after a blur of sigma 25 the strongest is 7.8e-6.
    double min_corner_strength = 1e-5;
    double point_size = 4.0;    // KeyPoint::size given to tracked points (the residual noise model's reference)
};

// What a frame needs before it can be tracked into, independent of any other
// frame (so it can run on worker threads): its pyramid and candidate corners.
struct TrackFrame {
    std::vector<cv::Mat> pyramid;
    std::vector<cv::KeyPoint> corners;  // strongest first within each cell, spread over the grid
};

// gray: 8-bit, analysis resolution.
TrackFrame prepare_track_frame(const cv::Mat& gray, const PointTrackerParams& p);

// Tracks prev_points (in frame prev) into frame cur. Returns the surviving
// correspondences; `tracked` gets the survivors' new positions first (in
// correspondence order: cur_index = 0, 1, ...), then new corners of cur
// where the survivors leave room, up to p.points. `predict` maps a point of
// prev to where the last motion expects it in cur (the LK start).
Correspondences track_points(const TrackFrame& prev, const std::vector<cv::KeyPoint>& prev_points,
                             const TrackFrame& cur, const PointTrackerParams& p,
                             const std::function<cv::Point2f(const cv::Point2f&)>& predict,
                             std::vector<cv::KeyPoint>& tracked);

// The points a frame starts with when nothing is tracked into it: its own corners.
std::vector<cv::KeyPoint> seed_points(const TrackFrame& f, const PointTrackerParams& p);

}  // namespace aerostab
