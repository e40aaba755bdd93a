#include "aerostab/kalman_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "aerostab/assignment.hpp"

namespace aerostab {

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
    if (a.width <= 0 || a.height <= 0 || b.width <= 0 || b.height <= 0) return 0.0;
    const double ix = std::max(0.0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
    const double iy = std::max(0.0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
    const double inter = ix * iy;
    return inter / (a.area() + b.area() - inter);
}

namespace {

cv::Point2d apply(const cv::Matx33d& m, cv::Point2d p) {
    const double w = m(2, 0) * p.x + m(2, 1) * p.y + m(2, 2);
    return {(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2)) / w, (m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)) / w};
}

cv::Rect2d grow(const cv::Rect2d& b, double m) { return {b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m}; }

double overlap_of_smaller(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double s = std::min(a.area(), b.area());
    return s > 0 ? (a & b).area() / s : 0.0;
}

// Measurement noise of a box centre: localisation gets worse with size.
double centre_sigma(const TrackerParams& p, double w, double h) { return std::max(p.meas_sigma, 0.12 * std::max(w, h)); }

}  // namespace

MultiTracker::MultiTracker(const TrackerParams& p) : p_(p) {}

cv::Rect2d MultiTracker::box_of(const Track& t) const {
    const double w = std::max(1.0, t.x(4)), h = std::max(1.0, t.x(5));
    return {t.x(0) - 0.5 * w, t.x(1) - 0.5 * h, w, h};
}

void MultiTracker::predict(int64_t frame, const cv::Matx33d& m, bool motion_known) {
    frame_ = frame;
    // Camera: pixel coordinates with the pixel-centre convention; boxes use
    // the edge convention (centre of pixel i at i + 0.5).
    if (motion_known) ground_from_cur_ = ground_from_cur_ * m.inv();
    if (first_frame_ < 0) first_frame_ = frame;
    const int64_t slot = frame - first_frame_;
    if (slot >= 0) {
        if (static_cast<int64_t>(ground_from_frame_.size()) <= slot)
            ground_from_frame_.resize(static_cast<size_t>(slot) + 1, ground_from_cur_);
        ground_from_frame_[static_cast<size_t>(slot)] = ground_from_cur_;
    }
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
            c1 = apply(m, c0);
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
    const int nt = static_cast<int>(live_.size()), nd = static_cast<int>(dets.size());
    // Velocities within max(0.3 px/frame, 30 %): one object, or objects moving together.
    const auto moving_alike = [](const Track& a, const Track& b) {
        const double speed = std::max(a.x.segment<2>(2).norm(), b.x.segment<2>(2).norm());
        return (a.x.segment<2>(2) - b.x.segment<2>(2)).norm() <= std::max(0.3, 0.3 * speed);
    };
    // Clearly different velocities (apart by >= max(0.5 px/frame, half the
    // faster one)): two objects crossing, not fragments of one with noisy velocities.
    const auto moving_apart = [](const Track& a, const Track& b) {
        const double speed = std::max(a.x.segment<2>(2).norm(), b.x.segment<2>(2).norm());
        return (a.x.segment<2>(2) - b.x.segment<2>(2)).norm() >= std::max(0.5, 0.5 * speed);
    };
    // Inside a merged detection (a crossing) this frame or the one before.
    const auto recently_occluded = [this](const Track& t) { return t.last_occluded >= 0 && frame_ - t.last_occluded <= 1; };
    // Gated cost: normalised Mahalanobis distance of the centre plus (1 - IoU).
    std::vector<double> cost(static_cast<size_t>(nt) * nd, kForbidden);
    for (int i = 0; i < nt; ++i) {
        const Track& t = live_[i];
        const cv::Rect2d pb = box_of(t);
        for (int j = 0; j < nd; ++j) {
            const cv::Rect2d& b = dets[j].box;
            const Eigen::Vector2d y(b.x + 0.5 * b.width - t.x(0), b.y + 0.5 * b.height - t.x(1));
            const double sc = centre_sigma(p_, b.width, b.height);
            const Eigen::Matrix2d S = t.P.block<2, 2>(0, 0) + Eigen::Matrix2d::Identity() * (sc * sc);
            const double d2 = y.dot(S.inverse() * y);
            const double iou = box_iou(pb, b);
            if (d2 > p_.gate_chi2 && y.norm() > p_.gate_min_px && iou < 0.1) continue;
            const double ratio = std::max(pb.area(), b.area()) / std::max(1e-9, std::min(pb.area(), b.area()));
            // A detection that contains the track may be its fragments joined.
            const bool grows = b.area() > pb.area() && overlap_of_smaller(pb, b) > 0.7;
            if (ratio > p_.max_area_ratio * (grows ? 4.0 : 1.0)) continue;
            double c = std::min(d2, 4.0 * p_.gate_chi2) / p_.gate_chi2 + (1.0 - iou);
            if (dets[j].has_velocity && t.hits >= 2) {
                const Eigen::Vector2d dv(dets[j].velocity.x - t.x(2), dets[j].velocity.y - t.x(3));
                const double vs = std::max(p_.velocity_sigma, dets[j].velocity_sigma);
                const Eigen::Matrix2d Sv = t.P.block<2, 2>(2, 2) + Eigen::Matrix2d::Identity() * (vs * vs);
                const double v2 = dv.dot(Sv.inverse() * dv);
                // Velocity consistency: a settled track never takes a
                // detection that moves clearly otherwise (another object
                // passing, or two objects seen as one region).
                if (t.hits >= p_.velocity_gate_hits && v2 > p_.gate_chi2) continue;
                c += std::min(v2, 4.0 * p_.gate_chi2) / p_.gate_chi2;
            }
            cost[static_cast<size_t>(i) * nd + j] = c;
        }
    }
    const std::vector<int> match = solve_assignment(cost, nt, nd);
    // A detection covering the predictions of two or more confirmed tracks
    // is objects passing each other, seen as one: it corrects none of them
    // (their velocities carry them through) and their misses do not count.
    // (Tracks that move alike inside one detection are one object twice: the
    // duplicate rule below takes care of them.)
    std::vector<int> covers(nd, 0);
    std::vector<std::vector<int>> covered_by(nt), covering(nd);
    for (int j = 0; j < nd; ++j)
        for (int i = 0; i < nt; ++i) {
            const Track& t = live_[i];
            if (!t.confirmed || t.misses > p_.max_misses) continue;
            if (overlap_of_smaller(box_of(t), dets[j].box) > 0.5) {
                covering[j].push_back(i);
                covered_by[i].push_back(j);
            }
        }
    for (int j = 0; j < nd; ++j)
        for (size_t a = 0; a < covering[j].size() && !covers[j]; ++a)
            for (size_t b = a + 1; b < covering[j].size(); ++b) {
                if (!moving_alike(live_[covering[j][a]], live_[covering[j][b]])) covers[j] = 2;
            }
    // Unless one of them dominates it: a vehicle with a person beside it is
    // still the vehicle's detection (box at least 3x each other's, the
    // detection at most 2x its own, each other track settled, >= velocity_gate_hits
    // hits, and moving clearly otherwise). That one is corrected, the others coast.
    std::vector<int> dominant(nd, -1);
    for (int j = 0; j < nd; ++j) {
        if (covers[j] < 2) continue;
        for (int i : covering[j]) {
            const double a = box_of(live_[i]).area();
            bool dom = dets[j].box.area() <= 2.0 * a;
            for (int o : covering[j])
                dom = dom && (o == i || (box_of(live_[o]).area() * 3.0 <= a && moving_apart(live_[i], live_[o]) &&
                                         live_[o].hits >= p_.velocity_gate_hits));
            if (dom) dominant[j] = i;
        }
    }
    std::vector<char> taken(nd, 0);
    for (int i = 0; i < nt; ++i) {
        Track& t = live_[i];
        bool occluded = false;
        for (int j : covered_by[i]) occluded = occluded || covers[j] >= 2;
        const bool dominates = match[i] >= 0 && dominant[match[i]] == i;
        if (dominates) {
            occluded = false;
            t.last_occluded = frame_;
        }
        // Hysteresis: a track that was inside a merged detection lately keeps
        // coasting while its detection still touches the other one of the
        // pair (the blob splits gradually; its parts would bend the velocities).
        if (!occluded && !dominates && match[i] >= 0 && recently_occluded(t))
            for (int b = 0; b < nt && !occluded; ++b) {
                const Track& o = live_[b];
                if (b == i || !o.confirmed || !recently_occluded(o) || !moving_apart(t, o)) continue;
                occluded = overlap_of_smaller(box_of(o), dets[match[i]].box) > 0.1;
            }
        if (occluded && t.occluded < 2 * p_.max_misses) {
            if (match[i] >= 0) taken[match[i]] = 1;
            ++t.occluded;
            t.last_occluded = frame_;
            ++t.since_keypoints;
            continue;
        }
        t.occluded = 0;
        if (match[i] >= 0) {
            taken[match[i]] = 1;
            correct(t, dets[match[i]]);
            t.measured = true;
            ++t.hits;
            t.misses = 0;
            if (dets[match[i]].keypoints) t.scan_born = false;
            if (!t.confirmed && t.hits >= (t.scan_born ? p_.confirm_hits_scan : p_.confirm_hits)) t.confirmed = true;
        } else {
            ++t.misses;
        }
        if (t.measured) {
            t.ground.push_back(apply(ground_from_cur_, {t.x(0), t.x(1)}));
            t.since_keypoints = dets[match[i]].keypoints ? 0 : t.since_keypoints + 1;
        } else {
            ++t.since_keypoints;
        }
    }
    // New tentative tracks from detections nobody took, unless the detection
    // is a fragment of a track that already took another detection.
    for (int j = 0; j < nd; ++j) {
        if (taken[j]) continue;
        bool fragment = false;
        for (const Track& t : live_)
            if (t.measured && overlap_of_smaller(box_of(t), dets[j].box) > 0.3) fragment = true;
        if (fragment) continue;
        Track t;
        t.key = next_key_++;
        const cv::Rect2d& b = dets[j].box;
        t.x << b.x + 0.5 * b.width, b.y + 0.5 * b.height, 0, 0, b.width, b.height;
        const double sc = centre_sigma(p_, b.width, b.height);
        t.P = Mat6::Zero();
        t.P(0, 0) = t.P(1, 1) = sc * sc;
        t.P(2, 2) = t.P(3, 3) = 4.0;  // unknown velocity: a few px/frame
        t.P(4, 4) = t.P(5, 5) = std::pow(std::max(1.0, 0.2 * std::max(b.width, b.height)), 2);
        if (dets[j].has_velocity) {
            t.x(2) = dets[j].velocity.x;
            t.x(3) = dets[j].velocity.y;
            t.P(2, 2) = t.P(3, 3) = p_.velocity_sigma * p_.velocity_sigma;
        }
        t.hits = 1;
        t.measured = true;
        t.confirmed = p_.confirm_hits <= 1;
        t.ground.push_back(apply(ground_from_cur_, {t.x(0), t.x(1)}));
        t.since_keypoints = dets[j].keypoints ? 0 : 1;
        t.scan_born = !dets[j].keypoints;
        if (t.scan_born) t.confirmed = p_.confirm_hits_scan <= 1;
        live_.push_back(std::move(t));
    }
    // Duplicates: two tracks on one object (its parts, or the object and a
    // ghost of it) overlap and move alike; the one with fewer hits goes.
    for (size_t i = 0; i < live_.size(); ++i)
        for (size_t j = 0; j < live_.size(); ++j) {
            // Both seen lately (two tracks on one object often take its
            // detections in turns).
            if (i == j || live_[i].misses > 2 || live_[j].misses > 2) continue;
            const Track &a = live_[i], &b = live_[j];
            const bool b_weaker = b.hits < a.hits || (b.hits == a.hits && b.key > a.key);
            if (!b_weaker) continue;
            const cv::Rect2d ba = box_of(a), bb = box_of(b);
            const double ov = overlap_of_smaller(ba, bb);
            const Eigen::Vector2d dv = a.x.segment<2>(2) - b.x.segment<2>(2);
            const double speed = std::max(a.x.segment<2>(2).norm(), b.x.segment<2>(2).norm());
            const bool alike = moving_alike(a, b);
            // Two tracks that coasted through one merged detection lately are
            // objects passing each other: their boxes overlap for a while by
            // design, also just after the detection splits again.
            if (recently_occluded(a) && recently_occluded(b) && moving_apart(a, b)) continue;
            const double side = std::max({ba.width, ba.height, bb.width, bb.height});
            const double fgap = std::max(p_.duplicate_gap, 0.5 * p_.fragment_gap_ratio * side);
            // Fragments: moving closely alike (within max(0.2, 15 %)), both seen this frame.
            const bool fragment = a.measured && b.measured && dv.norm() <= std::max(0.2, 0.15 * speed) &&
                                  (grow(ba, fgap) & grow(bb, fgap)).area() > 0;
            if (ov > 0.5 || fragment || (alike && overlap_of_smaller(grow(ba, p_.duplicate_gap), grow(bb, p_.duplicate_gap)) > 0.2)) {
                live_[j].misses = 1 << 20;  // retired below
                live_[j].absorbed_by = a.key;
            }
        }
    // Record this frame, then end what has to end.
    std::vector<Track> keep;
    keep.reserve(live_.size());
    for (Track& t : live_) {
        if (t.confirmed && t.id == 0) t.id = next_id_++;
        if (t.misses < (1 << 20)) {
            TrackPoint pt;
            pt.frame = frame_;
            pt.box = box_of(t);
            t.point_ground.push_back(apply(ground_from_cur_, {t.x(0), t.x(1)}));
            pt.measured = t.measured;
            pt.confidence = std::clamp(t.measured ? 0.5 + 0.1 * std::min(t.hits, 5) : 0.5 * std::pow(0.9, t.misses),
                                       0.0, 1.0);
            t.points.push_back(pt);
        }
        const int limit = t.confirmed ? p_.max_misses : p_.tentative_max_misses;
        if (t.misses > limit) retire(t);
        else keep.push_back(std::move(t));
    }
    live_ = std::move(keep);
}

double MultiTracker::travel(const std::vector<cv::Point2d>& g) {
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

cv::Point2d MultiTracker::to_ground(int64_t frame, cv::Point2d p) const {
    const int64_t s = std::clamp<int64_t>(frame - first_frame_, 0, static_cast<int64_t>(ground_from_frame_.size()) - 1);
    return apply(ground_from_frame_[static_cast<size_t>(s)], p);
}

cv::Point2d MultiTracker::from_ground(int64_t frame, cv::Point2d g) const {
    const int64_t s = std::clamp<int64_t>(frame - first_frame_, 0, static_cast<int64_t>(ground_from_frame_.size()) - 1);
    return apply(ground_from_frame_[static_cast<size_t>(s)].inv(), g);
}

void MultiTracker::retire(Track& t) {
    if (!t.confirmed) return;
    while (!t.points.empty() && !t.points.back().measured) {
        t.points.pop_back();
        t.point_ground.pop_back();
    }
    if (t.points.empty()) return;
    Done d;
    d.id = t.id;
    d.key = t.key;
    d.absorbed_by = t.absorbed_by;
    d.points = std::move(t.points);
    d.ground = std::move(t.point_ground);
    done_.push_back(std::move(d));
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
        v.travel = travel(t.ground);
        v.since_keypoints = t.since_keypoints;
        out.push_back(v);
    }
    return out;
}

std::vector<FinishedTrack> MultiTracker::finish() {
    for (Track& t : live_) retire(t);
    live_.clear();
    std::vector<Done> done = std::move(done_);
    done_.clear();
    // A track that ended as a fragment or duplicate of another, and lived
    // mostly inside it, was that object all along: it is not reported.
    {
        std::vector<Done> kept;
        for (const Done& d : done) {
            const Done* host = nullptr;
            for (const Done& h : done)
                if (d.absorbed_by && h.key == d.absorbed_by) host = &h;
            bool inside = false;
            if (host) {
                int in = 0;
                for (const TrackPoint& p : d.points)
                    for (const TrackPoint& q : host->points)
                        if (q.frame == p.frame) {
                            const double g = 0.25 * std::max(q.box.width, q.box.height);
                            in += overlap_of_smaller(p.box, grow(q.box, g)) > 0.5;
                        }
                inside = in >= 0.7 * static_cast<double>(d.points.size());
            }
            if (!inside) kept.push_back(d);
        }
        done = std::move(kept);
    }
    std::sort(done.begin(), done.end(), [](const Done& a, const Done& b) { return a.points.front().frame < b.points.front().frame; });

    // Stitch: candidate links a -> b, cheapest first.
    struct Link {
        double cost;
        size_t a, b;
    };
    std::vector<Link> links;
    for (size_t a = 0; a < done.size(); ++a) {
        const Done& A = done[a];
        const int64_t a1 = A.points.back().frame;
        // Ground velocity over A's last (up to 10) frames.
        const size_t na = A.points.size(), back = std::min<size_t>(10, na - 1);
        cv::Point2d v(0, 0);
        if (back > 0) {
            const double df = double(A.points[na - 1].frame - A.points[na - 1 - back].frame);
            if (df > 0) v = (A.ground[na - 1] - A.ground[na - 1 - back]) * (1.0 / df);
        }
        for (size_t b = 0; b < done.size(); ++b) {
            const Done& B = done[b];
            const int64_t b0 = B.points.front().frame;
            const int64_t gap = b0 - a1;
            if (b == a || gap < 1 || gap > p_.stitch_gap) continue;
            const cv::Point2d pred = A.ground.back() + v * double(gap);
            const double d = cv::norm(pred - B.ground.front());
            const double tol = p_.stitch_radius + 0.2 * double(gap);
            const cv::Rect2d &ba = A.points.back().box, &bb = B.points.front().box;
            const double ratio = std::max(ba.area(), bb.area()) / std::max(1e-9, std::min(ba.area(), bb.area()));
            if (d > tol || ratio > p_.max_area_ratio) continue;
            links.push_back({d / tol + 0.01 * double(gap), a, b});
        }
    }
    std::sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.cost < y.cost; });
    std::vector<long> next(done.size(), -1), prev(done.size(), -1);
    for (const Link& l : links) {
        if (next[l.a] >= 0 || prev[l.b] >= 0) continue;
        // No cycles: b must not already lead to a.
        long c = static_cast<long>(l.b);
        bool cycle = false;
        while (c >= 0 && !cycle) {
            cycle = c == static_cast<long>(l.a);
            c = next[static_cast<size_t>(c)];
        }
        if (cycle) continue;
        next[l.a] = static_cast<long>(l.b);
        prev[l.b] = static_cast<long>(l.a);
    }

    std::vector<FinishedTrack> out;
    std::vector<std::vector<std::pair<int64_t, cv::Point2d>>> measured_of;  // per out: measured frames over the ground
    for (size_t h = 0; h < done.size(); ++h) {
        if (prev[h] >= 0) continue;  // not the head of a chain
        FinishedTrack f;
        f.id = done[h].id;
        std::vector<cv::Point2d> measured;
        std::vector<std::pair<int64_t, cv::Point2d>> mf;
        for (long c = static_cast<long>(h); c >= 0; c = next[static_cast<size_t>(c)]) {
            const Done& D = done[static_cast<size_t>(c)];
            if (!f.points.empty()) {  // fill the gap over the ground
                const TrackPoint last = f.points.back();
                const cv::Point2d g0 = to_ground(last.frame, {last.box.x + 0.5 * last.box.width, last.box.y + 0.5 * last.box.height});
                const cv::Point2d g1 = D.ground.front();
                const TrackPoint& first = D.points.front();
                const double span = double(first.frame - last.frame);
                for (int64_t fr = last.frame + 1; fr < first.frame; ++fr) {
                    const double t = double(fr - last.frame) / span;
                    const cv::Point2d c2 = from_ground(fr, g0 + (g1 - g0) * t);
                    const double w = last.box.width + (first.box.width - last.box.width) * t;
                    const double hh = last.box.height + (first.box.height - last.box.height) * t;
                    TrackPoint pt;
                    pt.frame = fr;
                    pt.box = {c2.x - 0.5 * w, c2.y - 0.5 * hh, w, hh};
                    pt.confidence = 0.3;
                    pt.measured = false;
                    f.points.push_back(pt);
                }
            }
            for (size_t i = 0; i < D.points.size(); ++i) {
                f.points.push_back(D.points[i]);
                if (D.points[i].measured) {
                    measured.push_back(D.ground[i]);
                    mf.emplace_back(D.points[i].frame, D.ground[i]);
                }
            }
        }
        if (travel(measured) < p_.min_travel) continue;
        out.push_back(std::move(f));
        measured_of.push_back(std::move(mf));
    }
    backfill(out, measured_of);
    std::sort(out.begin(), out.end(), [](const FinishedTrack& a, const FinishedTrack& b) { return a.id < b.id; });
    return out;
}

void MultiTracker::backfill(std::vector<FinishedTrack>& out,
                            const std::vector<std::vector<std::pair<int64_t, cv::Point2d>>>& measured) const {
    if (p_.backfill <= 0 || frame_size_.width <= 0 || frame_size_.height <= 0 || first_frame_ < 0) return;
    // Who is where: every reported box per frame, so a backfilled box never
    // lands on another track (one that object had before, or a neighbour).
    std::vector<std::vector<std::pair<size_t, cv::Rect2d>>> at(ground_from_frame_.size());
    auto slot = [&](int64_t fr) { return static_cast<size_t>(fr - first_frame_); };
    for (size_t i = 0; i < out.size(); ++i)
        for (const TrackPoint& p : out[i].points)
            if (p.frame >= first_frame_ && slot(p.frame) < at.size()) at[slot(p.frame)].emplace_back(i, p.box);
    const cv::Rect2d frame(1.0, 1.0, frame_size_.width - 2.0, frame_size_.height - 2.0);
    for (size_t i = 0; i < out.size(); ++i) {
        const auto& m = measured[i];
        FinishedTrack& f = out[i];
        if (m.size() < 8 || f.points.empty()) continue;
        // Ground velocity: least squares over the first (up to 20) measured frames.
        const size_t n = std::min<size_t>(20, m.size());
        double st = 0, stt = 0;
        cv::Point2d sp(0, 0), stp(0, 0);
        for (size_t k = 0; k < n; ++k) {
            const double t = double(m[k].first - m[0].first);
            st += t;
            stt += t * t;
            sp += m[k].second;
            stp += m[k].second * t;
        }
        const double den = double(n) * stt - st * st;
        if (den <= 0) continue;
        const cv::Point2d v = (stp * double(n) - sp * st) * (1.0 / den);
        const cv::Point2d g0 = (sp - v * st) * (1.0 / double(n));  // at m[0].first
        // How well the path is known: residual of the fit, and how it grows
        // going back. Extend only while the extrapolated centre is known to
        // within a fifth of the box's shorter side (at least 0.75 px).
        double r2 = 0.0;
        for (size_t k = 0; k < n; ++k) {
            const cv::Point2d e = m[k].second - (g0 + v * double(m[k].first - m[0].first));
            r2 += e.dot(e);
        }
        r2 /= std::max<size_t>(1, n - 2);
        const double tm = st / double(n), stt_c = stt - double(n) * tm * tm;
        const TrackPoint first = f.points.front();
        const double side = std::min(first.box.width, first.box.height);
        if (side < 2.0 || stt_c <= 0) continue;  // no object is thinner than 2 px
        const double tol = std::max(0.75, 0.2 * side);
        // The backfill explains a late start only: it must reach the clip's
        // first frame or the edge of the view (where the object came in).
        // An object that would have to appear out of nowhere gets none.
        std::vector<TrackPoint> front;
        bool explained = first.frame == first_frame_;
        for (int64_t fr = first.frame - 1; fr >= first_frame_ && fr >= first.frame - p_.backfill; --fr) {
            const double dt = double(fr - m[0].first) - tm;
            if (std::sqrt(r2 / double(n) + r2 * dt * dt / stt_c) > tol) break;
            const cv::Point2d c = from_ground(fr, g0 + v * double(fr - m[0].first));
            const cv::Rect2d b(c.x - 0.5 * first.box.width, c.y - 0.5 * first.box.height, first.box.width, first.box.height);
            if ((b & frame).area() < b.area() - 1e-9) {  // leaving the view
                explained = true;
                break;
            }
            bool taken = false;
            for (const auto& [j, ob] : at[slot(fr)]) taken = taken || (j != i && overlap_of_smaller(b, ob) > 0.3);
            if (taken) break;
            if (fr == first_frame_) explained = true;
            TrackPoint pt;
            pt.frame = fr;
            pt.box = b;
            pt.confidence = 0.3;
            pt.measured = false;
            front.push_back(pt);
        }
        if (front.empty() || !explained) continue;
        std::reverse(front.begin(), front.end());
        for (const TrackPoint& p : front) at[slot(p.frame)].emplace_back(i, p.box);
        f.points.insert(f.points.begin(), front.begin(), front.end());
    }
}

}  // namespace aerostab
