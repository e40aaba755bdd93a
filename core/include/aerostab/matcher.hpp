// matcher.hpp — correspondences between consecutive frames with Lowe's ratio
// test: a match is kept only when its nearest neighbour is clearly nearer
// than the second nearest (distance ratio below `ratio`).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/feature_detector.hpp"

namespace aerostab {

struct Correspondences {
    std::vector<cv::Point2d> prev;  // in the previous frame
    std::vector<cv::Point2d> cur;   // the same points in the current frame
    std::vector<int> prev_index;    // keypoint index in the previous frame's Features
    std::vector<int> cur_index;
};

Correspondences match_ratio(const Features& prev, const Features& cur, double ratio);

// Guided matching: the same ratio test, but each current keypoint is compared
// only with the previous keypoints within `radius` pixels of where `predict`
// puts it in the previous frame (the last camera motion continued). About 20x
// fewer descriptor distances than match_ratio at 1000 keypoints; the caller
// falls back to match_ratio when the prediction was wrong (few matches).
// predict: current-frame point -> expected previous-frame point.
template <class Predict>
Correspondences match_guided(const Features& prev, const Features& cur, double ratio, double radius,
                             Predict predict);
Correspondences match_guided_impl(const Features& prev, const Features& cur, double ratio, double radius,
                                  const std::vector<cv::Point2f>& predicted);

template <class Predict>
Correspondences match_guided(const Features& prev, const Features& cur, double ratio, double radius,
                             Predict predict) {
    std::vector<cv::Point2f> p(cur.keypoints.size());
    for (size_t i = 0; i < p.size(); ++i) p[i] = predict(cur.keypoints[i].pt);
    return match_guided_impl(prev, cur, ratio, radius, p);
}

}  // namespace aerostab
