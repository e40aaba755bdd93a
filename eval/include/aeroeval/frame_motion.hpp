// frame_motion.hpp — frame-to-frame motion for the still-less "jitter" mode
// (the judge's estimator; independent of the project's core/ on purpose).
//
// GFTT corners on the previous frame (masked off black borders), pyramidal
// Lucas-Kanade to the current frame with a forward-backward check, then a
// 4-DOF similarity (cv::estimateAffinePartial2D, RANSAC + LM refinement), or
// with `homography` the dominant plane's homography (cv::findHomography,
// RANSAC + LM): on an oblique view with depth, the ground's motion, where a
// similarity is a compromise between the ground, the roofs and the perspective.
// The accumulated path uses frame 0 as the "world": H_0 = I,
// H_k = M_k * H_{k-1} with M_k mapping frame k-1 px -> frame k px. Where a
// pair fails, the previous pair's motion is reused (and counted as failed).
#pragma once

#include "aeroeval/camera.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace aeroeval {

struct FrameMotionOptions {
    int max_corners = 600;
    double quality = 0.005;
    double min_distance = 7.0;
    int lk_window = 21;
    int lk_levels = 3;
    double fb_max_px = 0.5;   // forward-backward consistency limit
    double ransac_px = 1.0;
    int min_inliers = 20;
    int max_side = 0;         // track on frames downscaled to this longer side (0 = full size)
    bool homography = false;  // the pair's homography instead of its similarity
};

struct PairMotion {
    bool ok = false;
    Mat3 prev_to_cur = Mat3::eye();  // full-resolution pixels
    int tracked = 0;
    int inliers = 0;
};

// Thread-safe.
PairMotion estimatePairMotion(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const FrameMotionOptions& opt);

// Accumulates pair motions into a world(frame 0)->frame path.
class MotionAccumulator {
public:
    void add(const PairMotion& m);  // call once per frame after the first
    void addFirst() { path_.push_back(Mat3::eye()); }
    const std::vector<Mat3>& path() const { return path_; }
    int failed() const { return failed_; }

private:
    std::vector<Mat3> path_;
    Mat3 last_ = Mat3::eye();
    int failed_ = 0;
};

}  // namespace aeroeval
