#include "aerostab/residual_scoring.hpp"

#include <algorithm>
#include <cmath>

#include "aerostab/box_geometry.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/parallax.hpp"
#include "aerostab/robust_statistics.hpp"

namespace aerostab {

namespace {

// What the scoring of one frame works on.
struct Scoring {
    const MovingObjectParams& p;
    cv::Size size;
    const Correspondences& m;
    const std::vector<uint8_t>& inliers;
    std::vector<int> windows;     // l = 1, 2, 4, ..., W
    std::vector<double> g;        // per match: noise unit (keypoint scale)
    std::vector<cv::Point2d> e;   // per match and window: residual; NaN where the chain is too short
    std::vector<uint8_t> was_moving;  // per match: a candidate in the previous frame
};

// Window lengths 1, 2, 4, ..., then W ("mean": 1 only).
std::vector<int> window_lengths(const MovingObjectParams& p) {
    const int W = p.rule == "mean" ? 1 : p.chain_frames;
    std::vector<int> windows;
    for (int l = 1; l <= W; l *= 2) windows.push_back(l);
    if (windows.back() != W) windows.push_back(W);
    return windows;
}

// Localisation noise grows with the keypoint's scale: residuals are compared
// in units of g = max(1, sqrt(size / noise_size_ref)).
std::vector<double> noise_units(const MovingObjectParams& p, const Correspondences& m, const Features& cur) {
    const size_t n = m.prev.size();
    std::vector<double> g(n, 1.0);
    if (p.rule != "mean" && p.noise_size_ref > 0)
        for (size_t i = 0; i < n; ++i) {
            const int ck = m.cur_index[i];
            if (ck >= 0 && ck < static_cast<int>(cur.keypoints.size()))
                g[i] = std::max(1.0, std::sqrt(cur.keypoints[ck].size / p.noise_size_ref));
        }
    return g;
}

// Residual vectors per match and window: e_l = p_k - A(p_{k-l}).
std::vector<cv::Point2d> residuals(const Correspondences& m, const std::vector<KeypointChain>& chains,
                                   const cv::Matx33d& A, const std::vector<int>& windows) {
    const size_t n = m.prev.size(), nw = windows.size();
    const double nan = std::nan("");
    std::vector<cv::Point2d> e(n * nw, cv::Point2d(nan, nan));
    for (size_t i = 0; i < n; ++i) {
        const int pk = m.prev_index[i];
        const KeypointChain* c = pk >= 0 && pk < static_cast<int>(chains.size()) ? &chains[pk] : nullptr;
        for (size_t w = 0; w < nw; ++w) {
            const int l = windows[w];
            cv::Point2d ref;
            if (l == 1) ref = map_point(A, m.prev[i]);
            else if (c && static_cast<int>(c->past.size()) >= l - 1) ref = map_point(A, c->past[l - 2]);
            else break;
            e[i * nw + w] = m.cur[i] - ref;
        }
    }
    return e;
}

// The epipole of each window's residuals (parallax.hpp), where there are enough.
std::vector<EpipoleFit> window_epipoles(const Scoring& c) {
    const size_t n = c.m.cur.size(), nw = c.windows.size();
    std::vector<EpipoleFit> fits(nw);
    std::vector<cv::Point2d> warped, now;
    for (size_t w = 0; w < nw; ++w) {
        warped.clear(), now.clear();
        for (size_t i = 0; i < n; ++i) {
            if (std::isnan(c.e[i * nw + w].x)) continue;
            now.push_back(c.m.cur[i]);
            warped.push_back(c.m.cur[i] - c.e[i * nw + w]);
        }
        if (static_cast<int>(now.size()) < c.p.min_stat_samples) continue;
        fits[w] = fit_epipole(warped, now, {}, c.size, c.p.epipole);
        // Large residuals no epipole explains: the registration itself may be
        // off (over 8 frames of an orbit the similarity drifts by more than
        // 1 px almost everywhere); the two views' F does not need it.
        if (fits[w].tried && !fits[w].ok && c.p.epipole.fundamental_threshold > 0) {
            EpipoleFit f = fit_fundamental(warped, now, c.size, c.p.epipole);
            if (f.ok) fits[w] = std::move(f);
        }
    }
    return fits;
}

// The static-world test over the residuals: where an epipole explains a
// window, `test` becomes the part across the epipolar lines (and parallax
// below the ground); a window whose large residuals none explains is marked
// in `skip`, one tested against a fundamental matrix in `general`. True when
// some window shows parallax (an epipole explains it).
bool static_world_test(const Scoring& c, ResidualScores& s, std::vector<double>& test, std::vector<uint8_t>& skip,
                       std::vector<uint8_t>& general) {
    const Correspondences& m = c.m;
    const std::vector<cv::Point2d>& e = c.e;
    const std::vector<int>& windows = c.windows;
    const std::vector<uint8_t>& inliers = c.inliers;
    const MovingObjectParams& p = c.p;
    const size_t n = m.cur.size(), nw = windows.size();
    const std::vector<EpipoleFit> fits = window_epipoles(c);
    // A window too short to show the parallax takes the epipole of the
    // nearest longer one (the camera's heading changes little in W
    // frames). A window whose large residuals no epipole explains (the
    // heading turned, or the registration drifted over it) is not
    // trusted in a scene that shows parallax elsewhere: it is not tested.
    const bool any_ok = std::any_of(fits.begin(), fits.end(), [](const EpipoleFit& f) { return f.ok; });
    for (size_t w = nw; w-- > 0;) {
        const EpipoleFit* f = &fits[w];
        if (any_ok && f->tried && !f->ok) {
            s.parallax[w] = 1;
            skip[w] = 1;
            continue;
        }
        for (size_t u = w + 1; u < nw && !f->ok; ++u) f = &fits[u];
        for (size_t u = w; u-- > 0 && !f->ok;) f = &fits[u];
        if (!f->ok) continue;
        s.parallax[w] = 1;
        general[w] = f->general;
        std::vector<ParallaxSplit> split(n);
        int above = 0, below = 0;
        for (size_t i = 0; i < n; ++i) {
            const cv::Point2d v = e[i * nw + w];
            if (std::isnan(v.x)) continue;
            split[i] = split_residual(*f, m.cur[i] - v, m.cur[i]);
            if (i < inliers.size() && inliers[i] && std::fabs(split[i].along) > p.epipole.min_residual)
                (split[i].along > 0 ? above : below)++;
        }
        // Structure stands on the ground: when (nearly) all of the
        // background's parallax has one sign, the ground is the reference
        // plane, and parallax of the other sign (a point "below the
        // ground") is motion along the epipolar line: a vehicle driving
        // along the flight direction. (Not against F: with the registration
        // off, the ground has no parallax of zero to take signs from.)
        const int sign = !f->general && above + below >= p.min_stat_samples
                             ? (above >= p.parallax_sign_share * (above + below)   ? 1
                                : below >= p.parallax_sign_share * (above + below) ? -1
                                                                                      : 0)
                             : 0;
        if (!s.epipole.ok) s.epipole = *f, s.parallax_sign = sign;  // the longest window comes first
        for (size_t i = 0; i < n; ++i) {
            if (std::isnan(e[i * nw + w].x)) continue;
            const ParallaxSplit& sp = split[i];
            // The epipole's direction error grows with the parallax itself.
            double t = std::max(0.0, sp.across - p.epipole.angle_tolerance * std::fabs(sp.along));
            if (sign != 0 && sign * sp.along < 0) t = std::max(t, std::hypot(sp.along, sp.across));
            test[i * nw + w] = t;
        }
    }
    return any_ok;
}


constexpr int kCells = kFrameCells * kFrameCells;

// Window w's level per cell of the frame grid (parallax.hpp) from the
// background points in it, into levels[0 .. kCells): a registration off by a
// little perspective or lens distortion leaves static residuals that grow
// towards the frame's edges, and one level for the whole frame flagged 10% of
// the static points within 20 px of the edge of a swaying low hover, against
// 1.3% further in. Last frame's candidates stay out of it. 0: too few points.
void cell_levels(const Scoring& c, const std::vector<double>& test, size_t w,
                 std::vector<std::vector<double>>& cell_mags, double* levels) {
    const MovingObjectParams& p = c.p;
    const size_t n = c.m.prev.size(), nw = c.windows.size();
    for (auto& v : cell_mags) v.clear();
    for (size_t i = 0; i < n; ++i) {
        const double t = test[i * nw + w];
        if (!std::isnan(t) && i < c.inliers.size() && c.inliers[i] && !c.was_moving[i])
            cell_mags[frame_cell(c.m.cur[i], c.size)].push_back(t / c.g[i]);
    }
    double raw[kCells] = {};
    for (int k = 0; k < kCells; ++k)
        if (static_cast<int>(cell_mags[k].size()) >= p.cell_min_samples) raw[k] = robust_level(cell_mags[k], p.robust_k);
    // The registration's error is smooth over the frame; one cell far above
    // all of its neighbours is an object whose slow part passed the camera
    // fit (a large box entering a static view). So a cell's level is at most
    // twice the highest of its neighbours' (once capped the corners of a low
    // hover, where the error is largest).
    for (int k = 0; k < kCells; ++k) {
        double next = 0.0;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int x = k % kFrameCells + dx, y = k / kFrameCells + dy;
                if ((dx || dy) && x >= 0 && x < kFrameCells && y >= 0 && y < kFrameCells)
                    next = std::max(next, raw[y * kFrameCells + x]);
            }
        levels[k] = std::min(raw[k], 2.0 * next);
    }
}

// T_l per window from the tested magnitudes (0: not tested), and the cell
// levels (cell_levels), which only ever raise the window's.
void window_thresholds(const Scoring& c, const std::vector<double>& test, const std::vector<uint8_t>& skip,
                       const std::vector<uint8_t>& general, ResidualScores& s) {
    const MovingObjectParams& p = c.p;
    const size_t n = c.m.prev.size(), nw = c.windows.size();
    std::vector<double> mags;
    std::vector<std::vector<double>> cell_mags(kCells);
    const bool cells = p.rule != "mean" && p.cell_min_samples > 0;
    if (cells) s.cell_thresholds.assign(nw * kCells, 0.0);
    for (size_t w = 0; w < nw; ++w) {
        if (cells && !skip[w]) cell_levels(c, test, w, cell_mags, &s.cell_thresholds[w * kCells]);
        mags.clear();
        for (size_t i = 0; i < n; ++i) {
            const double t = test[i * nw + w];
            if (std::isnan(t)) continue;
            if (p.rule == "mean" || (i < c.inliers.size() && c.inliers[i])) mags.push_back(t / c.g[i]);
        }
        if (p.rule == "mean") {
            if (mags.empty()) continue;
            double sum = 0.0;
            for (double x : mags) sum += x;
            s.thresholds[w] = sum / mags.size();
        } else {
            if (static_cast<int>(mags.size()) < p.min_stat_samples || skip[w]) continue;
            const double floor = general[w] ? std::max(p.min_residual, p.epipole.fundamental_min_test) : p.min_residual;
            s.thresholds[w] = std::max(floor, robust_level(mags, p.robust_k));
        }
    }
}

// A keypoint is a candidate in window l when |e_l| > T_l, its speed is
// plausible, and its motion is steady: at every doubling 2j <= l the newer
// half (e_j) and the older half (e_2j - e_j) agree within the noise (2 T_j)
// plus consistency_ratio of their size. A mismatch somewhere in the chain is
// a jump in one half and fails this test.
// In a frame that shows parallax (strict), occlusion edges (a roof corner
// over the ground) and repeated structure make keypoints that jump: there a
// keypoint must have been followed for parallax_min_chain frames and be
// steady over all of them. (Not in frames whose large residuals nothing
// explains: in a flat scene those are its movers.)
void score_match(const Scoring& c, size_t i, const std::vector<double>& test, bool strict, ResidualScores& s) {
    const MovingObjectParams& p = c.p;
    const std::vector<int>& windows = c.windows;
    const size_t nw = windows.size();
    const double gi = c.g[i];
    const int cell = s.cell_thresholds.empty() ? -1 : frame_cell(c.m.cur[i], c.size);  // -1: no cell levels
    bool steady = true;
    int seen = 0;
    for (size_t w = 0; w < nw && steady; ++w) {
        const cv::Point2d v = c.e[i * nw + w];
        if (std::isnan(v.x)) break;
        const int l = windows[w];
        seen = l;
        if (w > 0 && p.rule != "mean") {
            // e at half of this window (windows are 1, 2, 4, ..., then W).
            size_t h = 0;
            while (h + 1 < w && windows[h + 1] * 2 <= l) ++h;
            const cv::Point2d newer = c.e[i * nw + h], older = v - newer;
            const double tol = 2.0 * gi * std::max(s.thresholds[h], p.min_residual) +
                               p.consistency_ratio * std::max(std::hypot(newer.x, newer.y), std::hypot(older.x, older.y));
            const cv::Point2d dd = newer * (1.0 / windows[h]) - older * (1.0 / (l - windows[h]));
            if (std::hypot(dd.x, dd.y) * std::min(windows[h], l - windows[h]) > tol) steady = false;
            if (!steady) break;
        }
        if (!(s.thresholds[w] > 0)) continue;
        const double mag = std::hypot(v.x, v.y);
        if (mag / l > p.max_speed) break;
        const double T = cell < 0 ? s.thresholds[w] : std::max(s.thresholds[w], s.cell_thresholds[w * kCells + cell]);
        s.steady[i] = l;
        s.velocity[i] = v * (1.0 / l);  // the longest steady window wins
        s.velocity_sigma[i] = gi * T / l;
        s.score[i] = std::max(s.score[i], test[i * nw + w] / (gi * T));
    }
    if (strict && (!steady || seen < p.parallax_min_chain)) s.score[i] = 0.0;
    s.flag[i] = s.score[i] > 1.0;
}

}  // namespace

bool shows_parallax(const ResidualScores& s) {
    return std::any_of(s.parallax.begin(), s.parallax.end(), [](uint8_t v) { return v != 0; });
}

ResidualScores score_residuals(const MovingObjectParams& p, cv::Size analysis_size,
                               const std::vector<KeypointChain>& chains, const Correspondences& m,
                               const Features& cur, const cv::Matx33d& A, const std::vector<uint8_t>& inliers) {
    const size_t n = m.prev.size();
    Scoring c{p, analysis_size, m, inliers, window_lengths(p), noise_units(p, m, cur), {}, std::vector<uint8_t>(n, 0)};
    for (size_t i = 0; i < n; ++i) {
        const int pk = m.prev_index[i];
        c.was_moving[i] = pk >= 0 && pk < static_cast<int>(chains.size()) && chains[pk].moving;
    }
    c.e = residuals(m, chains, A, c.windows);
    const size_t nw = c.windows.size();
    ResidualScores s;
    s.flag.assign(n, 0);
    s.score.assign(n, 0.0);
    s.velocity.assign(n, cv::Point2d(0, 0));
    s.steady.assign(n, 0);
    s.velocity_sigma.assign(n, 0.0);
    s.thresholds.assign(nw, 0.0);
    s.parallax.assign(nw, 0);
    // What the test measures: the whole residual, or (parallax.hpp) where a
    // common epipole explains the residuals of the scene, only their part
    // across the epipolar lines: structure above the ground moves along them.
    std::vector<double> test(n * nw, std::nan(""));
    for (size_t i = 0; i < n * nw; ++i)
        if (!std::isnan(c.e[i].x)) test[i] = std::sqrt(c.e[i].x * c.e[i].x + c.e[i].y * c.e[i].y);  // not hypot: 3% of pass 1
    std::vector<uint8_t> skip(nw, 0), general(nw, 0);
    const bool depth = p.parallax && p.rule != "mean" && static_world_test(c, s, test, skip, general);
    window_thresholds(c, test, skip, general, s);
    for (size_t i = 0; i < n; ++i) score_match(c, i, test, depth, s);
    return s;
}

}  // namespace aerostab
