#include "aerostab/matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>

namespace aerostab {

Correspondences match_ratio(const Features& prev, const Features& cur, double ratio) {
    Correspondences c;
    if (prev.keypoints.size() < 2 || cur.keypoints.size() < 2 || prev.norm != cur.norm) return c;
    cv::BFMatcher matcher(cur.norm);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(cur.descriptors, prev.descriptors, knn, 2);
    for (const auto& m : knn) {
        if (m.size() < 2 || m[0].distance >= ratio * m[1].distance) continue;
        const auto& p = prev.keypoints[m[0].trainIdx].pt;
        const auto& q = cur.keypoints[m[0].queryIdx].pt;
        c.prev.emplace_back(p.x, p.y);
        c.cur.emplace_back(q.x, q.y);
        c.prev_index.push_back(m[0].trainIdx);
        c.cur_index.push_back(m[0].queryIdx);
    }
    return c;
}

Correspondences match_guided_impl(const Features& prev, const Features& cur, double ratio, double radius,
                                  const std::vector<cv::Point2f>& predicted) {
    Correspondences c;
    if (prev.keypoints.size() < 2 || cur.keypoints.size() < 2 || prev.norm != cur.norm || !(radius > 0)) return c;
    const bool hamming = cur.norm == cv::NORM_HAMMING;
    if (!hamming && (cur.descriptors.type() != CV_32F || prev.descriptors.type() != CV_32F)) return c;
    // Previous keypoints bucketed on a grid of radius-sized cells.
    float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
    for (const auto& k : prev.keypoints) {
        x0 = std::min(x0, k.pt.x); y0 = std::min(y0, k.pt.y);
        x1 = std::max(x1, k.pt.x); y1 = std::max(y1, k.pt.y);
    }
    const float cell = static_cast<float>(radius);
    const int cols = static_cast<int>((x1 - x0) / cell) + 1, rows = static_cast<int>((y1 - y0) / cell) + 1;
    std::vector<std::vector<int>> grid(static_cast<size_t>(cols) * rows);
    for (int j = 0; j < static_cast<int>(prev.keypoints.size()); ++j) {
        const auto& pt = prev.keypoints[j].pt;
        grid[static_cast<size_t>(int((pt.y - y0) / cell)) * cols + int((pt.x - x0) / cell)].push_back(j);
    }
    const int len = cur.descriptors.cols;
    const float r2 = cell * cell;
    for (int i = 0; i < static_cast<int>(cur.keypoints.size()); ++i) {
        const cv::Point2f p = predicted[i];
        const int cx = static_cast<int>(std::floor((p.x - x0) / cell)), cy = static_cast<int>(std::floor((p.y - y0) / cell));
        double best = std::numeric_limits<double>::max(), second = best;
        int best_j = -1;
        for (int gy = std::max(0, cy - 1); gy <= std::min(rows - 1, cy + 1); ++gy)
            for (int gx = std::max(0, cx - 1); gx <= std::min(cols - 1, cx + 1); ++gx)
                for (int j : grid[static_cast<size_t>(gy) * cols + gx]) {
                    const cv::Point2f d = prev.keypoints[j].pt - p;
                    if (d.x * d.x + d.y * d.y > r2) continue;
                    const double dist =
                        hamming ? double(cv::hal::normHamming(cur.descriptors.ptr<uchar>(i), prev.descriptors.ptr<uchar>(j), len))
                                : std::sqrt(double(cv::hal::normL2Sqr_(cur.descriptors.ptr<float>(i),
                                                                        prev.descriptors.ptr<float>(j), len)));
                    if (dist < best) {
                        second = best;
                        best = dist;
                        best_j = j;
                    } else if (dist < second) {
                        second = dist;
                    }
                }
        // A lone candidate has no second to compare with: it cannot pass.
        if (best_j < 0 || second == std::numeric_limits<double>::max() || !(best < ratio * second)) continue;
        const auto& pp = prev.keypoints[best_j].pt;
        const auto& q = cur.keypoints[i].pt;
        c.prev.emplace_back(pp.x, pp.y);
        c.cur.emplace_back(q.x, q.y);
        c.prev_index.push_back(best_j);
        c.cur_index.push_back(i);
    }
    return c;
}

}  // namespace aerostab
