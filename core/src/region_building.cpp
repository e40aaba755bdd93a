#include "aerostab/region_building.hpp"

#include <algorithm>
#include <cmath>

#include "aerostab/box_geometry.hpp"
#include "aerostab/region_clustering.hpp"
#include "aerostab/robust_statistics.hpp"

namespace aerostab {

namespace {

std::vector<CandidatePoint> candidate_points(const Correspondences& m, const Features& cur, const ResidualScores& sc) {
    std::vector<CandidatePoint> pts;
    for (size_t i = 0; i < m.prev.size(); ++i) {
        if (!sc.flag[i]) continue;
        CandidatePoint c;
        c.pos = m.cur[i];
        c.velocity = sc.velocity[i];
        c.score = sc.score[i];
        c.steady = sc.steady[i];
        c.velocity_sigma = sc.velocity_sigma[i];
        const int ck = m.cur_index[i];
        c.size = ck >= 0 && ck < static_cast<int>(cur.keypoints.size()) ? cur.keypoints[ck].size : 4.0;
        pts.push_back(c);
    }
    return pts;
}

// The region of one cluster: box, median velocity, mean score.
ObjectDetection cluster_region(const MovingObjectParams& p, const std::vector<CandidatePoint>& pts,
                               const std::vector<int>& cl) {
    ObjectDetection d;
    std::vector<double> vx, vy;
    bool first = true;
    for (int i : cl) {
        const double h = std::max(0.5 * p.min_box, 0.5 * p.keypoint_extent * pts[i].size);
        const cv::Rect2d b(pts[i].pos.x + 0.5 - h, pts[i].pos.y + 0.5 - h, 2 * h, 2 * h);
        d.box = first ? b : unite(d.box, b);
        first = false;
        vx.push_back(pts[i].velocity.x);
        vy.push_back(pts[i].velocity.y);
        d.score += pts[i].score;
    }
    d.score /= cl.size();
    d.points = static_cast<int>(cl.size());
    d.velocity = {median_of(vx), median_of(vy)};
    std::vector<double> vs;
    for (int i : cl) vs.push_back(pts[i].velocity_sigma);
    d.velocity_sigma = median_of(vs) / std::sqrt(double(cl.size()));
    d.has_velocity = true;
    d.lone = static_cast<int>(cl.size()) < p.min_points;
    return d;
}

// Whether regions a and b are one object seen twice: overlapping, or almost
// touching (parts of one object); farther apart (up to a share of the larger
// region's size) when they move closely alike (fragments of one large object).
bool one_object(const MovingObjectParams& p, const ObjectDetection& a, const ObjectDetection& b) {
    const bool close = overlap_by_spans(grow(a.box, p.merge_gap), grow(b.box, p.merge_gap)) > 0.0;
    const double side = std::max({a.box.width, a.box.height, b.box.width, b.box.height});
    const double fgap = 0.5 * std::min(p.fragment_gap_max, p.fragment_gap_ratio * side);
    const bool fragment = !close && a.points >= p.min_points && b.points >= p.min_points && fgap > p.merge_gap &&
                          overlap_by_spans(grow(a.box, fgap), grow(b.box, fgap)) > 0.0;
    if (!close && !fragment) return false;
    const cv::Point2d dv = a.velocity - b.velocity;
    const double vmax = std::max(std::hypot(a.velocity.x, a.velocity.y), std::hypot(b.velocity.x, b.velocity.y));
    const double share = fragment ? 0.5 : 1.0;
    return !(std::hypot(dv.x, dv.y) > share * (std::max(p.cluster.velocity_tolerance,
                                                        2.0 * (a.velocity_sigma + b.velocity_sigma)) +
                                               p.cluster.velocity_ratio * vmax));
}

void merge_regions(const MovingObjectParams& p, std::vector<ObjectDetection>& dets) {
    for (bool merged = true; merged;) {
        merged = false;
        for (size_t i = 0; i < dets.size() && !merged; ++i)
            for (size_t j = i + 1; j < dets.size() && !merged; ++j) {
                if (!one_object(p, dets[i], dets[j])) continue;
                const double wi = dets[i].points, wj = dets[j].points;
                dets[i].box = unite(dets[i].box, dets[j].box);
                dets[i].velocity = (dets[i].velocity * wi + dets[j].velocity * wj) * (1.0 / std::max(1.0, wi + wj));
                dets[i].score = std::max(dets[i].score, dets[j].score);
                dets[i].points += dets[j].points;
                dets[i].velocity_sigma = std::min(dets[i].velocity_sigma, dets[j].velocity_sigma);
                dets[i].refined = dets[i].refined || dets[j].refined;
                dets.erase(dets.begin() + static_cast<long>(j));
                merged = true;
            }
    }
}

}  // namespace

std::vector<ObjectDetection> build_regions(const MovingObjectParams& p, const Correspondences& m, const Features& cur,
                                           const ResidualScores& sc, const FrameHistory& history) {
    const std::vector<CandidatePoint> pts = candidate_points(m, cur, sc);
    std::vector<ObjectDetection> dets;
    for (const auto& cl : cluster_candidates(pts, p.cluster)) {
        // Enough keypoints, or one that has moved steadily for a while (a
        // mismatch does not: its chain jumps).
        bool lone_ok = false;
        for (int i : cl)
            lone_ok = lone_ok || (pts[i].steady >= p.single_point_frames && pts[i].score >= p.single_point_score);
        if (static_cast<int>(cl.size()) < p.min_points && !lone_ok) continue;
        dets.push_back(cluster_region(p, pts, cl));
    }
    // Frame-difference refinement of small regions.
    const bool depth = shows_parallax(sc);
    if (p.refine)
        for (auto& d : dets) {
            if (std::max(d.box.width, d.box.height) > p.refine_max_size) continue;
            cv::Rect2d b;
            double strength = 0.0;
            if (history.diff_box(p, d.box, std::hypot(d.velocity.x, d.velocity.y), {}, depth, b, strength)) {
                d.box = b;
                d.refined = true;
            }
        }
    // A lone keypoint is an object only where the frame difference agrees.
    dets.erase(std::remove_if(dets.begin(), dets.end(), [](const ObjectDetection& d) { return d.lone && !d.refined; }),
               dets.end());
    merge_regions(p, dets);
    for (auto& d : dets) {  // smallest box
        if (d.box.width < p.min_box) { d.box.x -= 0.5 * (p.min_box - d.box.width); d.box.width = p.min_box; }
        if (d.box.height < p.min_box) { d.box.y -= 0.5 * (p.min_box - d.box.height); d.box.height = p.min_box; }
    }
    return dets;
}

}  // namespace aerostab
