// residual_scoring.hpp — steps 1 and 2 of moving_objects.hpp: the residual
// motion of every matched keypoint over windows of 1, 2, 4, ...,
// chain_frames frames, the per-window thresholds ("robust" or "mean" rule),
// the static-world test (parallax.hpp) and the steadiness test; the result
// is a score per match (> 1: a moving candidate).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/feature_detector.hpp"
#include "aerostab/matcher.hpp"
#include "aerostab/parallax.hpp"

namespace aerostab {

struct MovingObjectParams;

// A keypoint of the previous frame with the positions it had before.
struct KeypointChain {
    std::vector<cv::Point2d> past;  // position at k-1, k-2, ... in frame k's pixels
    bool moving = false;            // it was a candidate
};

struct ResidualScores {
    std::vector<uint8_t> flag;        // per match: a candidate
    std::vector<double> score;        // per match: residual over threshold, best window
    std::vector<cv::Point2d> velocity;  // per match: residual px/frame of the longest steady window
    std::vector<double> velocity_sigma;
    std::vector<int> steady;  // longest window passing the steadiness test and tested against a threshold
    std::vector<double> thresholds;  // per window (l = 1, 2, 4, ...); 0 = not tested
    // per window and cell of the frame grid (parallax.hpp, frame_cell): the threshold where the static
    // points of that part of the frame leave larger residuals (0 = the window's)
    std::vector<double> cell_thresholds;
    std::vector<uint8_t> parallax;   // per window: the static-world test ran on the across part
    // The fit of the longest window that shows parallax (its epipole is where
    // the epipolar lines of the current frame meet, whatever the lag), and
    // the sign of the background's parallax along it (+1 towards the epipole,
    // -1 away, 0 unknown); epipole.ok false in a frame without parallax.
    EpipoleFit epipole;
    int parallax_sign = 0;
};

// Whether some window of the frame showed parallax (the static-world test ran on it).
bool shows_parallax(const ResidualScores& s);

// Scores of the matches m (prev -> cur) under the background's registration
// A (analysis pixels); chains: per keypoint of the previous frame
// (m.prev_index); inliers: the background's, per match.
ResidualScores score_residuals(const MovingObjectParams& p, cv::Size analysis_size,
                               const std::vector<KeypointChain>& chains, const Correspondences& m,
                               const Features& cur, const cv::Matx33d& A, const std::vector<uint8_t>& inliers);

}  // namespace aerostab
