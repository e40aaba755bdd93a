#include "aerostab/motion_exclusion.hpp"

#include <algorithm>

#include "aerostab/moving_objects.hpp"

namespace aerostab {

std::vector<uint8_t> NullMotionExclusion::fit_mask(const Correspondences& m, int) const {
    return std::vector<uint8_t>(m.prev.size(), 1);
}

std::vector<uint8_t> NullMotionExclusion::moving(const Correspondences& m, const Features&, const cv::Matx33d&,
                                                 const std::vector<uint8_t>&) const {
    return std::vector<uint8_t>(m.prev.size(), 0);
}

std::vector<uint8_t> DetectorMotionExclusion::fit_mask(const Correspondences& m, int min_inliers) const {
    const size_t n = m.prev.size();
    std::vector<uint8_t> usable(n, 1);
    const std::vector<uint8_t> ex = detector_.exclusion(m);
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i) kept += !ex[i];
    if (kept >= std::max<size_t>(static_cast<size_t>(min_inliers), static_cast<size_t>(min_background_share_ * n)))
        for (size_t i = 0; i < n; ++i) usable[i] = !ex[i];
    return usable;
}

std::vector<uint8_t> DetectorMotionExclusion::moving(const Correspondences& m, const Features& cur,
                                                     const cv::Matx33d& registration,
                                                     const std::vector<uint8_t>& inliers) const {
    return detector_.candidates(m, cur, registration, inliers);
}

}  // namespace aerostab
