#include "aerostab/ground_map.hpp"

#include <algorithm>

#include "aerostab/box_geometry.hpp"

namespace aerostab {

void GroundMap::advance(int64_t frame, const cv::Matx33d& m, bool motion_known) {
    if (motion_known) ground_from_cur_ = ground_from_cur_ * m.inv();
    if (first_frame_ < 0) first_frame_ = frame;
    const int64_t slot = frame - first_frame_;
    if (slot >= 0) {
        if (static_cast<int64_t>(ground_from_frame_.size()) <= slot)
            ground_from_frame_.resize(static_cast<size_t>(slot) + 1, ground_from_cur_);
        ground_from_frame_[static_cast<size_t>(slot)] = ground_from_cur_;
    }
}

cv::Point2d GroundMap::from_current(cv::Point2d p) const { return map_point(ground_from_cur_, p); }

cv::Point2d GroundMap::to_ground(int64_t frame, cv::Point2d p) const {
    const int64_t s = std::clamp<int64_t>(frame - first_frame_, 0, static_cast<int64_t>(ground_from_frame_.size()) - 1);
    return map_point(ground_from_frame_[static_cast<size_t>(s)], p);
}

cv::Point2d GroundMap::from_ground(int64_t frame, cv::Point2d g) const {
    const int64_t s = std::clamp<int64_t>(frame - first_frame_, 0, static_cast<int64_t>(ground_from_frame_.size()) - 1);
    return map_point(ground_from_frame_[static_cast<size_t>(s)].inv(), g);
}

double ground_travel(const std::vector<cv::Point2d>& g) {
    const size_t n = g.size();
    if (n < 2) return 0.0;
    const size_t k = std::max<size_t>(1, std::min<size_t>(5, n / 3));
    cv::Point2d a(0, 0), b(0, 0);
    for (size_t i = 0; i < k; ++i) {
        a += g[i];
        b += g[n - 1 - i];
    }
    return cv::norm(a - b) / k;
}

}  // namespace aerostab
