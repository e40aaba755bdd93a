#include "aerostab/offline_stitching.hpp"

#include <algorithm>

#include "aerostab/box_geometry.hpp"

namespace aerostab {

namespace {

// Without the absorbed tracks that lived mostly inside their absorber. The
// kept ones are moved, not copied: at the end of a long clip the tracks'
// points are most of pass 1's memory.
std::vector<EndedTrack> drop_inner_fragments(std::vector<EndedTrack> done) {
    std::vector<char> inside(done.size(), 0);
    for (size_t k = 0; k < done.size(); ++k) {
        const EndedTrack& d = done[k];
        const EndedTrack* host = nullptr;
        for (const EndedTrack& h : done)
            if (d.absorbed_by && h.key == *d.absorbed_by) host = &h;
        if (!host) continue;
        int in = 0;
        for (const TrackPoint& p : d.points)
            for (const TrackPoint& q : host->points)
                if (q.frame == p.frame) {
                    const double g = 0.25 * std::max(q.box.width, q.box.height);
                    in += overlap_of_smaller(p.box, grow(q.box, g)) > 0.5;
                }
        inside[k] = in >= 0.7 * static_cast<double>(d.points.size());
    }
    std::vector<EndedTrack> kept;
    for (size_t k = 0; k < done.size(); ++k)
        if (!inside[k]) kept.push_back(std::move(done[k]));
    return kept;
}

struct Link {
    double cost;
    size_t a, b;
};

// Candidate links a -> b (b continues a), cheapest first.
std::vector<Link> candidate_links(const std::vector<EndedTrack>& done, const TrackerParams& p) {
    std::vector<Link> links;
    for (size_t a = 0; a < done.size(); ++a) {
        const EndedTrack& A = done[a];
        const int64_t a1 = A.points.back().frame;
        // Ground velocity over A's last (up to 10) frames.
        const size_t na = A.points.size(), back = std::min<size_t>(10, na - 1);
        cv::Point2d v(0, 0);
        if (back > 0) {
            const double df = double(A.points[na - 1].frame - A.points[na - 1 - back].frame);
            if (df > 0) v = (A.ground[na - 1] - A.ground[na - 1 - back]) * (1.0 / df);
        }
        for (size_t b = 0; b < done.size(); ++b) {
            const EndedTrack& B = done[b];
            const int64_t b0 = B.points.front().frame;
            const int64_t gap = b0 - a1;
            if (b == a || gap < 1 || gap > p.stitch_gap) continue;
            const cv::Point2d pred = A.ground.back() + v * double(gap);
            const double d = cv::norm(pred - B.ground.front());
            const double tol = p.stitch_radius + 0.2 * double(gap);
            const cv::Rect2d &ba = A.points.back().box, &bb = B.points.front().box;
            const double ratio = std::max(ba.area(), bb.area()) / std::max(1e-9, std::min(ba.area(), bb.area()));
            if (d > tol || ratio > p.max_area_ratio) continue;
            links.push_back({d / tol + 0.01 * double(gap), a, b});
        }
    }
    std::sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.cost < y.cost; });
    return links;
}

// The links taken: next[a] = b, prev[b] = a (-1: none).
void take_links(const std::vector<Link>& links, std::vector<long>& next, std::vector<long>& prev) {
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
}

// Boxes between the last point of f and the first of D, interpolated over the ground.
void fill_gap(FinishedTrack& f, const EndedTrack& D, const GroundMap& ground) {
    const TrackPoint last = f.points.back();
    const cv::Point2d g0 =
        ground.to_ground(last.frame, {last.box.x + 0.5 * last.box.width, last.box.y + 0.5 * last.box.height});
    const cv::Point2d g1 = D.ground.front();
    const TrackPoint& first = D.points.front();
    const double span = double(first.frame - last.frame);
    for (int64_t fr = last.frame + 1; fr < first.frame; ++fr) {
        const double t = double(fr - last.frame) / span;
        const cv::Point2d c2 = ground.from_ground(fr, g0 + (g1 - g0) * t);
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

}  // namespace

std::vector<FinishedTrack> stitch_tracks(std::vector<EndedTrack> ended, const GroundMap& ground,
                                         const TrackerParams& p, std::vector<MeasuredPath>& measured_of) {
    std::vector<EndedTrack> done = drop_inner_fragments(std::move(ended));
    std::sort(done.begin(), done.end(),
              [](const EndedTrack& a, const EndedTrack& b) { return a.points.front().frame < b.points.front().frame; });
    std::vector<long> next(done.size(), -1), prev(done.size(), -1);
    take_links(candidate_links(done, p), next, prev);

    std::vector<FinishedTrack> out;
    measured_of.clear();
    for (size_t h = 0; h < done.size(); ++h) {
        if (prev[h] >= 0) continue;  // not the head of a chain
        FinishedTrack f;
        f.id = done[h].id;
        std::vector<cv::Point2d> measured;
        MeasuredPath mf;
        for (long c = static_cast<long>(h); c >= 0; c = next[static_cast<size_t>(c)]) {
            EndedTrack& D = done[static_cast<size_t>(c)];
            if (!f.points.empty()) fill_gap(f, D, ground);
            for (size_t i = 0; i < D.points.size(); ++i) {
                f.points.push_back(D.points[i]);
                if (D.points[i].measured) {
                    measured.push_back(D.ground[i]);
                    mf.emplace_back(D.points[i].frame, D.ground[i]);
                }
            }
            // Each track is in one chain only: its copy is not needed again.
            std::vector<TrackPoint>().swap(D.points);
            std::vector<cv::Point2d>().swap(D.ground);
        }
        if (ground_travel(measured) < p.min_travel) continue;
        if (static_cast<int>(measured.size()) < p.min_report_frames) continue;
        out.push_back(std::move(f));
        measured_of.push_back(std::move(mf));
    }
    return out;
}

}  // namespace aerostab
