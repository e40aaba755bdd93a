#include "aerostab/feature_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace aerostab {

std::vector<int> spread_order(const std::vector<cv::KeyPoint>& kps, cv::Size size, int grid_cols) {
    const int n = static_cast<int>(kps.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    const int cols = std::max(1, grid_cols);
    const int rows = std::max(1, static_cast<int>(std::lround(cols * double(size.height) / std::max(1, size.width))));
    const double cw = double(size.width) / cols, ch = double(size.height) / rows;
    auto cell_of = [&](const cv::KeyPoint& k) {
        const int cx = std::clamp(static_cast<int>(k.pt.x / cw), 0, cols - 1);
        const int cy = std::clamp(static_cast<int>(k.pt.y / ch), 0, rows - 1);
        return cy * cols + cx;
    };
    // Strongest first; stable so equal responses keep detection order (determinism).
    std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return kps[i].response > kps[j].response; });
    // Round-robin by rank inside the cell: every cell gives its best before any gives its second.
    std::vector<int> rank_in_cell(rows * cols, 0), rank(n);
    for (int i : order) rank[i] = rank_in_cell[cell_of(kps[i])]++;
    std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return rank[i] < rank[j]; });
    return order;
}

std::vector<int> select_spread(const std::vector<cv::KeyPoint>& kps, cv::Size size, int grid_cols, int max_total) {
    const int n = static_cast<int>(kps.size());
    if (n <= max_total) {
        std::vector<int> all(n);
        std::iota(all.begin(), all.end(), 0);
        return all;
    }
    std::vector<int> order = spread_order(kps, size, grid_cols);
    order.resize(max_total);
    std::sort(order.begin(), order.end());
    return order;
}

namespace {

Features keep(const std::vector<cv::KeyPoint>& kps, const cv::Mat& desc, const std::vector<int>& idx, int norm) {
    Features f;
    f.norm = norm;
    f.keypoints.reserve(idx.size());
    f.descriptors.create(static_cast<int>(idx.size()), desc.cols, desc.type());
    for (size_t r = 0; r < idx.size(); ++r) {
        f.keypoints.push_back(kps[idx[r]]);
        desc.row(idx[r]).copyTo(f.descriptors.row(static_cast<int>(r)));
    }
    return f;
}

}  // namespace

SiftDetector::SiftDetector(const DetectorParams& p)
    : params_(p), sift_(cv::SIFT::create(0, 3, p.contrast_threshold)) {}

Features SiftDetector::detect(const cv::Mat& gray) {
    // Detect everything, pick a spread-out subset, then describe only that
    // subset: descriptors are the expensive part once there are many points.
    std::vector<cv::KeyPoint> kps;
    sift_->detect(gray, kps);
    const auto idx = select_spread(kps, gray.size(), params_.grid_cols, params_.max_features);
    std::vector<cv::KeyPoint> kept;
    kept.reserve(idx.size());
    for (int i : idx) kept.push_back(kps[i]);
    Features f;
    f.norm = cv::NORM_L2;
    if (kept.empty()) return f;
    sift_->compute(gray, kept, f.descriptors);
    f.keypoints = std::move(kept);
    return f;
}

OrbDetector::OrbDetector(const DetectorParams& p) : params_(p), orb_(cv::ORB::create(p.max_features * 3)) {}

Features OrbDetector::detect(const cv::Mat& gray) {
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    orb_->detectAndCompute(gray, cv::noArray(), kps, desc);
    if (kps.empty()) return Features{{}, {}, cv::NORM_HAMMING};
    return keep(kps, desc, select_spread(kps, gray.size(), params_.grid_cols, params_.max_features), cv::NORM_HAMMING);
}

std::unique_ptr<FeatureDetector> make_feature_detector(const std::string& name, const DetectorParams& p) {
    if (name == "sift") return std::make_unique<SiftDetector>(p);
    if (name == "orb") return std::make_unique<OrbDetector>(p);
    return nullptr;
}

}  // namespace aerostab
