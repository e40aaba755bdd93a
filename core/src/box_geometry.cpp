#include "aerostab/box_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace aerostab {

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
    if (a.width <= 0 || a.height <= 0 || b.width <= 0 || b.height <= 0) return 0.0;
    const double ix = std::max(0.0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
    const double iy = std::max(0.0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
    const double inter = ix * iy;
    return inter / (a.area() + b.area() - inter);
}

cv::Rect2d unite(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
    const double x1 = std::max(a.x + a.width, b.x + b.width), y1 = std::max(a.y + a.height, b.y + b.height);
    return {x0, y0, x1 - x0, y1 - y0};
}

cv::Rect2d grow(const cv::Rect2d& b, double m) { return {b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m}; }

double overlap_of_smaller(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double s = std::min(a.area(), b.area());
    return s > 0 ? (a & b).area() / s : 0.0;
}

double overlap_by_spans(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double ix = std::max(0.0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
    const double iy = std::max(0.0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
    const double s = std::min(a.area(), b.area());
    return s > 0 ? ix * iy / s : 0.0;
}

bool inside(const cv::Rect2d& b, cv::Point2d p) {
    return p.x >= b.x && p.x <= b.x + b.width && p.y >= b.y && p.y <= b.y + b.height;
}

cv::Rect enclosing_pixels(const cv::Rect2d& b) {
    const int x0 = static_cast<int>(std::floor(b.x)), y0 = static_cast<int>(std::floor(b.y));
    return {x0, y0, static_cast<int>(std::ceil(b.x + b.width)) - x0, static_cast<int>(std::ceil(b.y + b.height)) - y0};
}

cv::Rect centres_inside(const cv::Rect2d& b, const cv::Rect& window) {
    const int x0 = static_cast<int>(std::ceil(b.x - 0.5)), x1 = static_cast<int>(std::floor(b.x + b.width - 0.5));
    const int y0 = static_cast<int>(std::ceil(b.y - 0.5)), y1 = static_cast<int>(std::floor(b.y + b.height - 0.5));
    const cv::Rect r = cv::Rect(x0, y0, std::max(0, x1 - x0 + 1), std::max(0, y1 - y0 + 1)) & window;
    return r.empty() ? cv::Rect() : r - window.tl();
}

}  // namespace aerostab
