// box_geometry.hpp — boxes (cv::Rect2d, analysis pixels, "edge" convention:
// pixel i spans [i, i+1)) and points under a 3x3 map, as the detector and
// the tracker use them.
#pragma once

#include <opencv2/core.hpp>

namespace aerostab {

// Intersection over union of two boxes (0 when either is empty).
double box_iou(const cv::Rect2d& a, const cv::Rect2d& b);

// The smallest box holding both.
cv::Rect2d unite(const cv::Rect2d& a, const cv::Rect2d& b);

// b grown by m on every side.
cv::Rect2d grow(const cv::Rect2d& b, double m);

// Intersection area over the smaller box's area (0 when that is empty).
// Two spellings that round differently in the last bit, each kept where it
// was used so the analysis stays bit-identical: overlap_of_smaller takes the
// intersection from cv::Rect2d's operator& (the tracker), overlap_by_spans
// from the spans' min/max (the detector).
double overlap_of_smaller(const cv::Rect2d& a, const cv::Rect2d& b);
double overlap_by_spans(const cv::Rect2d& a, const cv::Rect2d& b);

// p inside b, edges included.
bool inside(const cv::Rect2d& b, cv::Point2d p);

// The pixels of `window` (in its own coordinates) whose centres lie inside b
// (as inside() decides: edges included).
cv::Rect centres_inside(const cv::Rect2d& b, const cv::Rect& window);

// Analysis-pixel box -> frame-pixel box.
inline cv::Rect2d scale_box(const cv::Rect2d& b, double fx, double fy) {
    return {b.x * fx, b.y * fy, b.width * fx, b.height * fy};
}

// p under the projective map H.
inline cv::Point2d map_point(const cv::Matx33d& H, cv::Point2d p) {
    const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
    return {(H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w};
}

}  // namespace aerostab
