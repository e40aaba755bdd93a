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

namespace {

// Of the cells of an 8 x 6 grid over the matches' extent that hold a match,
// the share that hold a kept one.
double kept_spread(const Correspondences& m, const std::vector<uint8_t>& excluded) {
    constexpr int kCols = 8, kRows = 6;
    if (m.prev.empty()) return 0.0;
    double x0 = m.prev[0].x, x1 = x0, y0 = m.prev[0].y, y1 = y0;
    for (const auto& p : m.prev) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    std::vector<uint8_t> any(kCols * kRows, 0), kept(kCols * kRows, 0);
    for (size_t i = 0; i < m.prev.size(); ++i) {
        const int c = std::min(kCols - 1, static_cast<int>((m.prev[i].x - x0) / (x1 - x0 + 1e-9) * kCols));
        const int r = std::min(kRows - 1, static_cast<int>((m.prev[i].y - y0) / (y1 - y0 + 1e-9) * kRows));
        any[r * kCols + c] = 1;
        if (!excluded[i]) kept[r * kCols + c] = 1;
    }
    const int a = static_cast<int>(std::count(any.begin(), any.end(), 1));
    return a ? static_cast<double>(std::count(kept.begin(), kept.end(), 1)) / a : 0.0;
}

}  // namespace

std::vector<uint8_t> DetectorMotionExclusion::fit_mask(const Correspondences& m, int min_inliers) const {
    const size_t n = m.prev.size();
    std::vector<uint8_t> usable(n, 1);
    const std::vector<uint8_t> ex = detector_.exclusion(m);
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i) kept += !ex[i];
    // Trusted when what remains can be fitted and is either a large enough
    // share of the matches, or spread over most of the area they cover: a
    // large textured mover may hold most keypoints while the weakly textured
    // background still shows all around it, and then it must stay out.
    const bool enough = kept >= static_cast<size_t>(min_inliers) && kept >= kMinSpreadKept;
    const bool share = kept >= std::max<size_t>(static_cast<size_t>(min_inliers),
                                                static_cast<size_t>(min_background_share_ * n));
    if (share || (enough && kept_spread(m, ex) >= kMinSpread))
        for (size_t i = 0; i < n; ++i) usable[i] = !ex[i];
    return usable;
}

std::vector<uint8_t> DetectorMotionExclusion::moving(const Correspondences& m, const Features& cur,
                                                     const cv::Matx33d& registration,
                                                     const std::vector<uint8_t>& inliers) const {
    return detector_.candidates(m, cur, registration, inliers);
}

}  // namespace aerostab
