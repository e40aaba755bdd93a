// The life of a track (kalman_tracker.hpp): measured or missed, born,
// absorbed as a duplicate or fragment, recorded, retired.
#include <algorithm>
#include <cmath>

#include "aerostab/kalman_tracker.hpp"

namespace aerostab {

void MultiTracker::measure(Track& t, const TrackDetection* d) {
    if (!d) {
        ++t.misses;
        ++t.since_keypoints;
        return;
    }
    correct(t, *d);
    t.measured = true;
    t.measurement = d->box;
    ++t.hits;
    t.misses = 0;
    if (d->keypoints) t.scan_born = false;
    if (!t.confirmed && t.hits >= (t.scan_born ? p_.confirm_hits_scan : p_.confirm_hits)) t.confirmed = true;
    t.ground.push_back(ground_.from_current({t.x(0), t.x(1)}));
    t.since_keypoints = d->keypoints ? 0 : t.since_keypoints + 1;
}

void MultiTracker::start_tracks(const std::vector<TrackDetection>& dets, const std::vector<char>& taken) {
    // New tentative tracks from detections nobody took, unless the detection
    // is a fragment of a track that already took another detection.
    for (size_t j = 0; j < dets.size(); ++j) {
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
        t.ground.push_back(ground_.from_current({t.x(0), t.x(1)}));
        t.since_keypoints = dets[j].keypoints ? 0 : 1;
        t.scan_born = !dets[j].keypoints;
        if (t.scan_born) t.confirmed = p_.confirm_hits_scan <= 1;
        live_.push_back(std::move(t));
    }
}

void MultiTracker::absorb_duplicates() {
    // Duplicates: two tracks on one object (its parts, or the object and a
    // ghost of it) overlap and move alike; the one with fewer hits goes.
    for (size_t i = 0; i < live_.size(); ++i)
        for (size_t j = 0; j < live_.size(); ++j) {
            // Both alive and seen lately (two tracks on one object often take
            // its detections in turns).
            if (i == j || live_[i].absorbed_by || live_[j].absorbed_by || live_[i].misses > 2 || live_[j].misses > 2)
                continue;
            const Track &a = live_[i], &b = live_[j];
            const bool b_weaker = b.hits < a.hits || (b.hits == a.hits && b.key > a.key);
            if (!b_weaker) continue;
            const cv::Rect2d ba = box_of(a), bb = box_of(b);
            const double ov = overlap_of_smaller(ba, bb);
            const Eigen::Vector2d dv = a.x.segment<2>(2) - b.x.segment<2>(2);
            const double speed = std::max(a.x.segment<2>(2).norm(), b.x.segment<2>(2).norm());
            const bool alike = moving_alike(a.x.segment<2>(2), b.x.segment<2>(2));
            // Two tracks that coasted through one merged detection lately are
            // objects passing each other: their boxes overlap for a while by
            // design, also just after the detection splits again.
            if (recently_occluded(a) && recently_occluded(b) && moving_apart(a.x.segment<2>(2), b.x.segment<2>(2)))
                continue;
            const double side = std::max({ba.width, ba.height, bb.width, bb.height});
            const double fgap = std::max(p_.duplicate_gap, 0.5 * p_.fragment_gap_ratio * side);
            // Fragments: moving closely alike (within max(0.2, 15 %)), both seen this frame.
            const bool fragment = a.measured && b.measured && dv.norm() <= std::max(0.2, 0.15 * speed) &&
                                  (grow(ba, fgap) & grow(bb, fgap)).area() > 0;
            if (ov > 0.5 || fragment ||
                (alike && overlap_of_smaller(grow(ba, p_.duplicate_gap), grow(bb, p_.duplicate_gap)) > 0.2))
                live_[j].absorbed_by = a.key;  // ends in record_and_retire
        }
}

void MultiTracker::record_and_retire() {
    // Record this frame, then end what has to end.
    std::vector<Track> keep;
    keep.reserve(live_.size());
    for (Track& t : live_) {
        if (t.confirmed && t.id == 0) t.id = next_id_++;
        if (!t.absorbed_by) {
            TrackPoint pt;
            pt.frame = frame_;
            pt.box = box_of(t);
            t.point_ground.push_back(ground_.from_current({t.x(0), t.x(1)}));
            pt.measured = t.measured;
            pt.confidence = std::clamp(t.measured ? 0.5 + 0.1 * std::min(t.hits, 5) : 0.5 * std::pow(0.9, t.misses),
                                       0.0, 1.0);
            t.points.push_back(pt);
        }
        const int limit = t.confirmed ? p_.max_misses : p_.tentative_max_misses;
        if (t.absorbed_by || t.misses > limit) retire(t);
        else keep.push_back(std::move(t));
    }
    live_ = std::move(keep);
}

void MultiTracker::retire(Track& t) {
    if (!t.confirmed) return;
    while (!t.points.empty() && !t.points.back().measured) {
        t.points.pop_back();
        t.point_ground.pop_back();
    }
    if (t.points.empty()) return;
    EndedTrack d;
    d.id = t.id;
    d.key = t.key;
    d.absorbed_by = t.absorbed_by;
    d.points = std::move(t.points);
    d.ground = std::move(t.point_ground);
    done_.push_back(std::move(d));
}

}  // namespace aerostab
