// Crossings: objects passing each other, seen as one detection
// (kalman_tracker.hpp, "Life of a track").
#include "aerostab/kalman_tracker.hpp"

namespace aerostab {

bool MultiTracker::recently_occluded(const Track& t) const {
    // Inside a merged detection (a crossing) this frame or the one before.
    return t.last_occluded && frame_ - *t.last_occluded <= 1;
}

MultiTracker::Crossings MultiTracker::find_crossings(const std::vector<TrackDetection>& dets) const {
    const int nt = static_cast<int>(live_.size()), nd = static_cast<int>(dets.size());
    // A detection covering the predictions of two or more confirmed tracks
    // is objects passing each other, seen as one: it corrects none of them
    // (their velocities carry them through) and their misses do not count.
    // (Tracks that move alike inside one detection are one object twice: the
    // duplicate rule takes care of them.)
    Crossings c;
    c.merged.assign(nd, 0);
    c.covered_by.assign(nt, {});
    c.dominant.assign(nd, -1);
    std::vector<std::vector<int>> covering(nd);
    for (int j = 0; j < nd; ++j)
        for (int i = 0; i < nt; ++i) {
            const Track& t = live_[i];
            if (!t.confirmed || t.misses > p_.max_misses) continue;
            if (overlap_of_smaller(box_of(t), dets[j].box) > 0.5) {
                covering[j].push_back(i);
                c.covered_by[i].push_back(j);
            }
        }
    for (int j = 0; j < nd; ++j)
        for (size_t a = 0; a < covering[j].size() && !c.merged[j]; ++a)
            for (size_t b = a + 1; b < covering[j].size(); ++b)
                if (!moving_alike(live_[covering[j][a]].x.segment<2>(2), live_[covering[j][b]].x.segment<2>(2)))
                    c.merged[j] = 1;
    // Unless one of them dominates it: a vehicle with a person beside it is
    // still the vehicle's detection (box at least 3x each other's, the
    // detection at most 2x its own, each other track either settled, >=
    // velocity_gate_hits hits, and moving clearly otherwise, or not settled
    // yet while this one is). That one is corrected, the others coast. A
    // young track inside a large settled one cannot stop it: it would coast
    // through its own detection for 2 x max_misses frames.
    for (int j = 0; j < nd; ++j) {
        if (!c.merged[j]) continue;
        for (int i : covering[j]) {
            const Track& big = live_[i];
            const double a = box_of(big).area();
            bool dom = dets[j].box.area() <= 2.0 * a;
            for (int o : covering[j]) {
                if (o == i) continue;
                const Track& other = live_[o];
                const bool settled = other.hits >= p_.velocity_gate_hits;
                dom = dom && box_of(other).area() * 3.0 <= a &&
                      (settled ? moving_apart(big.x.segment<2>(2), other.x.segment<2>(2))
                               : big.hits >= p_.velocity_gate_hits);
            }
            if (dom) c.dominant[j] = i;
        }
    }
    return c;
}

bool MultiTracker::coasts(int i, const std::vector<TrackDetection>& dets, const std::vector<int>& match,
                          const Crossings& c) {
    Track& t = live_[i];
    bool occluded = false;
    for (int j : c.covered_by[i]) occluded = occluded || c.merged[j];
    const bool dominates = match[i] >= 0 && c.dominant[match[i]] == i;
    if (dominates) {
        occluded = false;
        t.last_occluded = frame_;
    }
    // Hysteresis: a track that was inside a merged detection lately keeps
    // coasting while its detection still touches the other one of the pair
    // (the blob splits gradually; its parts would bend the velocities).
    if (!occluded && !dominates && match[i] >= 0 && recently_occluded(t))
        for (int b = 0; b < static_cast<int>(live_.size()) && !occluded; ++b) {
            const Track& o = live_[b];
            if (b == i || !o.confirmed || !recently_occluded(o) || !moving_apart(t.x.segment<2>(2), o.x.segment<2>(2)))
                continue;
            occluded = overlap_of_smaller(box_of(o), dets[match[i]].box) > 0.1;
        }
    // A crossing lasts at most 2 * max_misses frames.
    return occluded && t.occluded < 2 * p_.max_misses;
}

}  // namespace aerostab
