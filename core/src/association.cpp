// Association of the predicted tracks and the frame's detections
// (kalman_tracker.hpp: the gated cost, then the Hungarian assignment).
#include <algorithm>

#include <Eigen/Dense>

#include "aerostab/assignment.hpp"
#include "aerostab/kalman_tracker.hpp"

namespace aerostab {

double MultiTracker::association_cost(const Track& t, const TrackDetection& d) const {
    const cv::Rect2d pb = box_of(t);
    const cv::Rect2d& b = d.box;
    // Normalised Mahalanobis distance of the centre plus (1 - IoU), gated.
    const Eigen::Vector2d y(b.x + 0.5 * b.width - t.x(0), b.y + 0.5 * b.height - t.x(1));
    const double sc = centre_sigma(p_, b.width, b.height);
    const Eigen::Matrix2d S = t.P.block<2, 2>(0, 0) + Eigen::Matrix2d::Identity() * (sc * sc);
    const double d2 = y.dot(S.inverse() * y);
    const double iou = box_iou(pb, b);
    if (d2 > p_.gate_chi2 && y.norm() > p_.gate_min_px && iou < 0.1) return kForbidden;
    const double ratio = std::max(pb.area(), b.area()) / std::max(1e-9, std::min(pb.area(), b.area()));
    // A detection that contains the track may be its fragments joined.
    const bool grows = b.area() > pb.area() && overlap_of_smaller(pb, b) > 0.7;
    if (ratio > p_.max_area_ratio * (grows ? 4.0 : 1.0)) return kForbidden;
    double c = std::min(d2, 4.0 * p_.gate_chi2) / p_.gate_chi2 + (1.0 - iou);
    if (d.has_velocity && t.hits >= 2) {
        const Eigen::Vector2d dv(d.velocity.x - t.x(2), d.velocity.y - t.x(3));
        const double vs = std::max(p_.velocity_sigma, d.velocity_sigma);
        const Eigen::Matrix2d Sv = t.P.block<2, 2>(2, 2) + Eigen::Matrix2d::Identity() * (vs * vs);
        const double v2 = dv.dot(Sv.inverse() * dv);
        // Velocity consistency: a settled track never takes a detection that
        // moves clearly otherwise (another object passing, or two objects
        // seen as one region).
        if (t.hits >= p_.velocity_gate_hits && v2 > p_.gate_chi2) return kForbidden;
        c += std::min(v2, 4.0 * p_.gate_chi2) / p_.gate_chi2;
    }
    return c;
}

std::vector<int> MultiTracker::associate(const std::vector<TrackDetection>& dets) const {
    const int nt = static_cast<int>(live_.size()), nd = static_cast<int>(dets.size());
    std::vector<double> cost(static_cast<size_t>(nt) * nd, kForbidden);
    for (int i = 0; i < nt; ++i)
        for (int j = 0; j < nd; ++j) cost[static_cast<size_t>(i) * nd + j] = association_cost(live_[i], dets[j]);
    return solve_assignment(cost, nt, nd);
}

}  // namespace aerostab
