#include "aerostab/kalman_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "aerostab/backfill.hpp"
#include "aerostab/offline_stitching.hpp"

namespace aerostab {

double centre_sigma(const TrackerParams& p, double w, double h) { return std::max(p.meas_sigma, 0.12 * std::max(w, h)); }

bool moving_alike(const Eigen::Vector2d& va, const Eigen::Vector2d& vb) {
    const double speed = std::max(va.norm(), vb.norm());
    return (va - vb).norm() <= std::max(0.3, 0.3 * speed);
}

bool moving_apart(const Eigen::Vector2d& va, const Eigen::Vector2d& vb) {
    const double speed = std::max(va.norm(), vb.norm());
    return (va - vb).norm() >= std::max(0.5, 0.5 * speed);
}

MultiTracker::MultiTracker(const TrackerParams& p) : p_(p) {}

cv::Rect2d MultiTracker::box_of(const Track& t) const {
    const double w = std::max(1.0, t.x(4)), h = std::max(1.0, t.x(5));
    return {t.x(0) - 0.5 * w, t.x(1) - 0.5 * h, w, h};
}

void MultiTracker::predict(int64_t frame, const cv::Matx33d& m, bool motion_known) {
    frame_ = frame;
    // Camera: pixel coordinates with the pixel-centre convention; boxes use
    // the edge convention (centre of pixel i at i + 0.5).
    ground_.advance(frame, m, motion_known);
    Mat6 F = Mat6::Identity();
    F(0, 2) = F(1, 3) = 1.0;
    const double q = p_.accel * p_.accel;
    Mat6 Q = Mat6::Zero();
    for (int a = 0; a < 2; ++a) {  // white-noise acceleration, per axis
        Q(a, a) = 0.25 * q;
        Q(a, a + 2) = Q(a + 2, a) = 0.5 * q;
        Q(a + 2, a + 2) = q;
    }
    Q(4, 4) = Q(5, 5) = p_.size_sigma * p_.size_sigma;
    for (Track& tr : live_) {
        // The camera's map near the track (its Jacobian there: a homography
        // of an oblique view scales and turns each part of the frame differently).
        Eigen::Matrix2d L = Eigen::Matrix2d::Identity();
        const cv::Point2d c0(tr.x(0) - 0.5, tr.x(1) - 0.5);
        cv::Point2d c1 = c0;
        if (motion_known) {
            c1 = map_point(m, c0);
            const double w = m(2, 0) * c0.x + m(2, 1) * c0.y + m(2, 2);
            for (int r = 0; r < 2; ++r)
                for (int k = 0; k < 2; ++k) L(r, k) = (m(r, k) - (r == 0 ? c1.x : c1.y) * m(2, k)) / w;
        }
        const double s = std::sqrt(std::abs(L.determinant()));
        Mat6 T = Mat6::Zero();
        T.block<2, 2>(0, 0) = L;
        T.block<2, 2>(2, 2) = L;
        T(4, 4) = s;
        T(5, 5) = s;
        tr.x(0) = c1.x + 0.5;
        tr.x(1) = c1.y + 0.5;
        tr.x.segment<2>(2) = L * tr.x.segment<2>(2);
        tr.x(4) *= s;
        tr.x(5) *= s;
        tr.P = T * tr.P * T.transpose();
        tr.x = F * tr.x;
        tr.P = F * tr.P * F.transpose() + Q;
        tr.measured = false;
    }
}

void MultiTracker::correct(Track& t, const TrackDetection& d) {
    using Mat46 = Eigen::Matrix<double, 4, 6>;
    Mat46 H = Mat46::Zero();
    H(0, 0) = H(1, 1) = H(2, 4) = H(3, 5) = 1.0;
    Eigen::Vector4d z(d.box.x + 0.5 * d.box.width, d.box.y + 0.5 * d.box.height, d.box.width, d.box.height);
    const double sc = centre_sigma(p_, d.box.width, d.box.height);
    const double ss = std::max(1.0, 0.2 * std::max(d.box.width, d.box.height));
    Eigen::Vector4d r(sc * sc, sc * sc, ss * ss, ss * ss);
    const Eigen::Matrix4d S = H * t.P * H.transpose() + Eigen::Matrix4d(r.asDiagonal());
    const Eigen::Matrix<double, 6, 4> K = t.P * H.transpose() * S.inverse();
    t.x += K * (z - H * t.x);
    t.P = (Mat6::Identity() - K * H) * t.P;
    if (d.has_velocity) {
        Eigen::Matrix<double, 2, 6> Hv = Eigen::Matrix<double, 2, 6>::Zero();
        Hv(0, 2) = Hv(1, 3) = 1.0;
        const double vs = std::max(p_.velocity_sigma, d.velocity_sigma);
        const Eigen::Matrix2d Sv = Hv * t.P * Hv.transpose() + Eigen::Matrix2d::Identity() * (vs * vs);
        const Eigen::Matrix<double, 6, 2> Kv = t.P * Hv.transpose() * Sv.inverse();
        t.x += Kv * (Eigen::Vector2d(d.velocity.x, d.velocity.y) - Hv * t.x);
        t.P = (Mat6::Identity() - Kv * Hv) * t.P;
    }
    t.P = 0.5 * (t.P + t.P.transpose());
}

void MultiTracker::update(const std::vector<TrackDetection>& dets) {
    const std::vector<int> match = associate(dets);
    const Crossings crossings = find_crossings(dets);
    std::vector<char> taken(dets.size(), 0);
    for (int i = 0; i < static_cast<int>(live_.size()); ++i) {
        Track& t = live_[i];
        if (match[i] >= 0) taken[match[i]] = 1;
        if (coasts(i, dets, match, crossings)) {
            ++t.occluded;
            t.last_occluded = frame_;
            ++t.since_keypoints;
            continue;
        }
        t.occluded = 0;
        measure(t, match[i] >= 0 ? &dets[match[i]] : nullptr);
    }
    start_tracks(dets, taken);
    absorb_duplicates();
    record_and_retire();
}

std::vector<TrackView> MultiTracker::tracks() const {
    std::vector<TrackView> out;
    out.reserve(live_.size());
    for (const Track& t : live_) {
        TrackView v;
        v.key = t.key;
        v.id = t.id;
        v.box = box_of(t);
        v.velocity = {t.x(2), t.x(3)};
        v.hits = t.hits;
        v.misses = t.misses;
        v.confirmed = t.confirmed;
        v.measured = t.measured;
        if (t.measured) v.measurement = t.measurement;
        v.travel = ground_travel(t.ground);
        v.since_keypoints = t.since_keypoints;
        out.push_back(v);
    }
    return out;
}

std::vector<FinishedTrack> MultiTracker::finish() {
    for (Track& t : live_) retire(t);
    live_.clear();
    std::vector<MeasuredPath> measured;
    std::vector<FinishedTrack> out = stitch_tracks(std::move(done_), ground_, p_, measured);
    done_.clear();
    backfill_tracks(out, measured, ground_, frame_size_, p_.backfill);
    std::sort(out.begin(), out.end(), [](const FinishedTrack& a, const FinishedTrack& b) { return a.id < b.id; });
    return out;
}

}  // namespace aerostab
