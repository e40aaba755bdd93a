// box_geometry.hpp — boxes (cv::Rect2d, analysis pixels, "edge" convention:
// pixel i spans [i, i+1)) and points under a 3x3 map, as the detector and
// the tracker use them.
#pragma once

#include <algorithm>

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

// The pixels b touches (its edges rounded outwards).
cv::Rect enclosing_pixels(const cv::Rect2d& b);

// Analysis-pixel box -> frame-pixel box.
inline cv::Rect2d scale_box(const cv::Rect2d& b, double fx, double fy) {
    return {b.x * fx, b.y * fy, b.width * fx, b.height * fy};
}

// p under the projective map H.
inline cv::Point2d map_point(const cv::Matx33d& H, cv::Point2d p) {
    const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
    return {(H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w};
}

// The box around b's corners under H.
inline cv::Rect2d map_box(const cv::Matx33d& H, const cv::Rect2d& b) {
    const cv::Point2d c[4] = {map_point(H, b.tl()), map_point(H, {b.x + b.width, b.y}), map_point(H, b.br()),
                              map_point(H, {b.x, b.y + b.height})};
    double x0 = c[0].x, x1 = c[0].x, y0 = c[0].y, y1 = c[0].y;
    for (const auto& q : c) {
        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace aerostab
