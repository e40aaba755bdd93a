#include "aerostab/backfill.hpp"

#include <algorithm>
#include <cmath>

#include "aerostab/box_geometry.hpp"

namespace aerostab {

namespace {

// Least-squares line g0 + v * (t - m[0].first) through the first (up to 20)
// measured positions, and how well it is known.
struct PathFit {
    bool ok = false;
    cv::Point2d v, g0;
    size_t n = 0;
    double r2 = 0.0, tm = 0.0, stt_c = 0.0;
    // Standard error of the extrapolated centre at frame offset dt from the mean time.
    double sigma(double dt) const { return std::sqrt(r2 / double(n) + r2 * dt * dt / stt_c); }
};

PathFit fit_path(const MeasuredPath& m) {
    PathFit f;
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
    if (den <= 0) return f;
    f.v = (stp * double(n) - sp * st) * (1.0 / den);
    f.g0 = (sp - f.v * st) * (1.0 / double(n));  // at m[0].first
    for (size_t k = 0; k < n; ++k) {
        const cv::Point2d e = m[k].second - (f.g0 + f.v * double(m[k].first - m[0].first));
        f.r2 += e.dot(e);
    }
    f.r2 /= std::max<size_t>(1, n - 2);
    f.n = n;
    f.tm = st / double(n);
    f.stt_c = stt - double(n) * f.tm * f.tm;
    f.ok = true;
    return f;
}

}  // namespace

void backfill_tracks(std::vector<FinishedTrack>& out, const std::vector<MeasuredPath>& measured,
                     const GroundMap& ground, cv::Size frame_size, int backfill) {
    if (backfill <= 0 || frame_size.width <= 0 || frame_size.height <= 0 || !ground.started()) return;
    const int64_t first_frame = ground.first_frame();
    // Who is where: every reported box per frame, so a backfilled box never
    // lands on another track (one that object had before, or a neighbour).
    std::vector<std::vector<std::pair<size_t, cv::Rect2d>>> at(ground.frames());
    auto slot = [&](int64_t fr) { return static_cast<size_t>(fr - first_frame); };
    for (size_t i = 0; i < out.size(); ++i)
        for (const TrackPoint& p : out[i].points)
            if (p.frame >= first_frame && slot(p.frame) < at.size()) at[slot(p.frame)].emplace_back(i, p.box);
    const cv::Rect2d frame(1.0, 1.0, frame_size.width - 2.0, frame_size.height - 2.0);
    for (size_t i = 0; i < out.size(); ++i) {
        const auto& m = measured[i];
        FinishedTrack& f = out[i];
        if (m.size() < 8 || f.points.empty()) continue;
        const PathFit fit = fit_path(m);
        if (!fit.ok) continue;
        const TrackPoint first = f.points.front();
        const double side = std::min(first.box.width, first.box.height);
        if (side < 2.0 || fit.stt_c <= 0) continue;  // no object is thinner than 2 px
        const double tol = std::max(0.75, 0.2 * side);
        std::vector<TrackPoint> front;
        bool explained = first.frame == first_frame;
        for (int64_t fr = first.frame - 1; fr >= first_frame && fr >= first.frame - backfill; --fr) {
            if (fit.sigma(double(fr - m[0].first) - fit.tm) > tol) break;
            const cv::Point2d c = ground.from_ground(fr, fit.g0 + fit.v * double(fr - m[0].first));
            const cv::Rect2d b(c.x - 0.5 * first.box.width, c.y - 0.5 * first.box.height, first.box.width,
                               first.box.height);
            if ((b & frame).area() < b.area() - 1e-9) {  // leaving the view
                explained = true;
                break;
            }
            bool taken = false;
            for (const auto& [j, ob] : at[slot(fr)]) taken = taken || (j != i && overlap_of_smaller(b, ob) > 0.3);
            if (taken) break;
            if (fr == first_frame) explained = true;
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
