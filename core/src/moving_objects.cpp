#include "aerostab/moving_objects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "aerostab/motion_model.hpp"
#include "aerostab/parallax.hpp"
#include "aerostab/ransac.hpp"

namespace aerostab {

namespace {

cv::Point2d apply(const cv::Matx33d& H, cv::Point2d p) {
    const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
    return {(H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w};
}

// Median of v (v is reordered).
double median_of(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    double m = v[h];
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + h));
    return m;
}

// median + k * 1.4826 * MAD of v (v is reordered).
double robust_level(std::vector<double>& v, double k) {
    const double med = median_of(v);
    for (double& x : v) x = std::fabs(x - med);
    return med + k * 1.4826 * median_of(v);
}

cv::Rect2d unite(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
    const double x1 = std::max(a.x + a.width, b.x + b.width), y1 = std::max(a.y + a.height, b.y + b.height);
    return {x0, y0, x1 - x0, y1 - y0};
}

cv::Rect2d grow(const cv::Rect2d& b, double m) { return {b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m}; }

double overlap_of_smaller(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double ix = std::max(0.0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
    const double iy = std::max(0.0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
    const double s = std::min(a.area(), b.area());
    return s > 0 ? ix * iy / s : 0.0;
}

bool inside(const cv::Rect2d& b, cv::Point2d p) {
    return p.x >= b.x && p.x <= b.x + b.width && p.y >= b.y && p.y <= b.y + b.height;
}

// The pixels of `window` (in its own coordinates) whose centres lie inside b
// (as inside() decides: edges included).
cv::Rect centres_inside(const cv::Rect2d& b, const cv::Rect& window) {
    const int x0 = static_cast<int>(std::ceil(b.x - 0.5)), x1 = static_cast<int>(std::floor(b.x + b.width - 0.5));
    const int y0 = static_cast<int>(std::ceil(b.y - 0.5)), y1 = static_cast<int>(std::floor(b.y + b.height - 0.5));
    const cv::Rect r = cv::Rect(x0, y0, std::max(0, x1 - x0 + 1), std::max(0, y1 - y0 + 1)) & window;
    return r.empty() ? cv::Rect() : r - window.tl();
}

}  // namespace

void validate(const MovingObjectParams& p) {
    if (p.rule != "robust" && p.rule != "mean")
        throw std::invalid_argument("unknown moving-object threshold rule '" + p.rule + "' (robust|mean)");
    if (p.chain_frames < 1 || p.chain_frames > 64) throw std::invalid_argument("chain_frames must be 1..64");
    if (p.diff_max_lag < 1 || p.diff_max_lag > 200) throw std::invalid_argument("diff_max_lag must be 1..200");
    if (p.scan_lag < 1 || p.scan_lag > p.diff_max_lag) throw std::invalid_argument("scan_lag must be 1..diff_max_lag");
    if (!(p.robust_k > 0) || !(p.cluster.radius > 0) || p.min_points < 1 || p.tracker.confirm_hits < 1 ||
        p.tracker.max_misses < 0 || !(p.tracker.gate_chi2 > 0))
        throw std::invalid_argument("moving-object parameters out of range");
}

MovingObjectDetector::MovingObjectDetector(const MovingObjectParams& p, cv::Size analysis_size)
    : p_(p), size_(analysis_size), tracker_(p.tracker) {
    validate(p);
    tracker_.set_frame_size(analysis_size);
}

std::vector<uint8_t> MovingObjectDetector::exclusion(const Correspondences& m) const {
    std::vector<uint8_t> out(m.prev.size(), 0);
    for (size_t i = 0; i < m.prev.size(); ++i) {
        const int pk = m.prev_index[i];
        if (pk >= 0 && pk < static_cast<int>(chains_.size()) && chains_[pk].moving) {
            out[i] = 1;
            continue;
        }
        const cv::Point2d e(m.prev[i].x + 0.5, m.prev[i].y + 0.5);
        for (const auto& b : memory_)
            if (inside(grow(b, p_.memory_margin), e)) {
                out[i] = 1;
                break;
            }
    }
    return out;
}

bool MovingObjectDetector::static_world_test(const Correspondences& m, const std::vector<cv::Point2d>& e,
                                             const std::vector<int>& windows, const std::vector<uint8_t>& inliers,
                                             Scored& s, std::vector<double>& test, std::vector<uint8_t>& skip) const {
    const size_t n = m.cur.size(), nw = windows.size();
    std::vector<EpipoleFit> fits(nw);
    std::vector<cv::Point2d> warped, now;
    for (size_t w = 0; w < nw; ++w) {
        warped.clear(), now.clear();
        for (size_t i = 0; i < n; ++i) {
            if (std::isnan(e[i * nw + w].x)) continue;
            now.push_back(m.cur[i]);
            warped.push_back(m.cur[i] - e[i * nw + w]);
        }
        if (static_cast<int>(now.size()) >= p_.min_stat_samples)
            fits[w] = fit_epipole(warped, now, {}, size_, p_.epipole);
    }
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
        std::vector<ParallaxSplit> split(n);
        int above = 0, below = 0;
        for (size_t i = 0; i < n; ++i) {
            const cv::Point2d v = e[i * nw + w];
            if (std::isnan(v.x)) continue;
            split[i] = split_residual(f->e, m.cur[i] - v, m.cur[i]);
            if (i < inliers.size() && inliers[i] && std::fabs(split[i].along) > p_.epipole.min_residual)
                (split[i].along > 0 ? above : below)++;
        }
        // Structure stands on the ground: when (nearly) all of the
        // background's parallax has one sign, the ground is the reference
        // plane, and parallax of the other sign (a point "below the
        // ground") is motion along the epipolar line: a vehicle driving
        // along the flight direction.
        const int sign = above + below >= p_.min_stat_samples
                             ? (above >= p_.parallax_sign_share * (above + below)   ? 1
                                : below >= p_.parallax_sign_share * (above + below) ? -1
                                                                                      : 0)
                             : 0;
        for (size_t i = 0; i < n; ++i) {
            if (std::isnan(e[i * nw + w].x)) continue;
            const ParallaxSplit& sp = split[i];
            // The epipole's direction error grows with the parallax itself.
            double t = std::max(0.0, sp.across - p_.epipole.angle_tolerance * std::fabs(sp.along));
            if (sign != 0 && sign * sp.along < 0) t = std::max(t, std::hypot(sp.along, sp.across));
            test[i * nw + w] = t;
            s.along_rate[i] = std::max(s.along_rate[i], std::fabs(sp.along) / windows[w]);
        }
    }
    return any_ok;
}

MovingObjectDetector::Scored MovingObjectDetector::score(const Correspondences& m, const Features& cur,
                                                         const cv::Matx33d& A, const std::vector<uint8_t>& inliers) const {
    const size_t n = m.prev.size();
    // Localisation noise grows with the keypoint's scale: residuals are
    // compared in units of g = max(1, sqrt(size / noise_size_ref)).
    std::vector<double> g(n, 1.0);
    if (p_.rule != "mean" && p_.noise_size_ref > 0)
        for (size_t i = 0; i < n; ++i) {
            const int ck = m.cur_index[i];
            if (ck >= 0 && ck < static_cast<int>(cur.keypoints.size()))
                g[i] = std::max(1.0, std::sqrt(cur.keypoints[ck].size / p_.noise_size_ref));
        }
    const int W = p_.rule == "mean" ? 1 : p_.chain_frames;
    std::vector<int> windows;
    for (int l = 1; l <= W; l *= 2) windows.push_back(l);
    if (windows.back() != W) windows.push_back(W);
    const size_t nw = windows.size();

    // Residual vectors per window; NaN where the chain is too short.
    const double nan = std::nan("");
    std::vector<cv::Point2d> e(n * nw, cv::Point2d(nan, nan));
    for (size_t i = 0; i < n; ++i) {
        const int pk = m.prev_index[i];
        const Chain* c = pk >= 0 && pk < static_cast<int>(chains_.size()) ? &chains_[pk] : nullptr;
        for (size_t w = 0; w < nw; ++w) {
            const int l = windows[w];
            cv::Point2d ref;
            if (l == 1) ref = apply(A, m.prev[i]);
            else if (c && static_cast<int>(c->past.size()) >= l - 1) ref = apply(A, c->past[l - 2]);
            else break;
            e[i * nw + w] = m.cur[i] - ref;
        }
    }
    Scored s;
    s.flag.assign(n, 0);
    s.score.assign(n, 0.0);
    s.velocity.assign(n, cv::Point2d(0, 0));
    s.steady.assign(n, 0);
    s.velocity_sigma.assign(n, 0.0);
    s.thresholds.assign(nw, 0.0);
    s.parallax.assign(nw, 0);
    s.along_rate.assign(n, 0.0);
    // What the test measures: the whole residual, or (parallax.hpp) where a
    // common epipole explains the residuals of the scene, only their part
    // across the epipolar lines: structure above the ground moves along them.
    std::vector<double> test(n * nw, nan);
    for (size_t i = 0; i < n * nw; ++i)
        if (!std::isnan(e[i].x)) test[i] = std::hypot(e[i].x, e[i].y);
    std::vector<uint8_t> skip(nw, 0);
    const bool depth = p_.parallax && p_.rule != "mean" && static_world_test(m, e, windows, inliers, s, test, skip);
    std::vector<double> mags;
    for (size_t w = 0; w < nw; ++w) {
        mags.clear();
        for (size_t i = 0; i < n; ++i) {
            const double t = test[i * nw + w];
            if (std::isnan(t)) continue;
            if (p_.rule == "mean" || (i < inliers.size() && inliers[i])) mags.push_back(t / g[i]);
        }
        if (p_.rule == "mean") {
            if (mags.empty()) continue;
            double sum = 0.0;
            for (double x : mags) sum += x;
            s.thresholds[w] = sum / mags.size();
        } else {
            if (static_cast<int>(mags.size()) < p_.min_stat_samples || skip[w]) continue;
            s.thresholds[w] = std::max(p_.min_residual, robust_level(mags, p_.robust_k));
        }
    }
    // A keypoint is a candidate in window l when |e_l| > T_l, its speed is
    // plausible, and its motion is steady: at every doubling 2j <= l the
    // newer half (e_j) and the older half (e_2j - e_j) agree within the noise
    // (2 T_j) plus consistency_ratio of their size. A mismatch somewhere in
    // the chain is a jump in one half and fails this test.
    // In a frame that shows parallax, occlusion edges (a roof corner over the
    // ground) and repeated structure make keypoints that jump: there a
    // keypoint must have been followed for parallax_min_chain frames and be
    // steady over all of them. (Not in frames whose large residuals nothing
    // explains: in a flat scene those are its movers.)
    const bool strict = depth;
    for (size_t i = 0; i < n; ++i) {
        bool steady = true;
        int seen = 0;
        for (size_t w = 0; w < nw && steady; ++w) {
            const cv::Point2d v = e[i * nw + w];
            if (std::isnan(v.x)) break;
            const int l = windows[w];
            seen = l;
            if (w > 0 && p_.rule != "mean") {
                // e at half of this window (windows are 1, 2, 4, ..., then W).
                size_t h = 0;
                while (h + 1 < w && windows[h + 1] * 2 <= l) ++h;
                const cv::Point2d newer = e[i * nw + h], older = v - newer;
                const double tol = 2.0 * g[i] * std::max(s.thresholds[h], p_.min_residual) +
                                   p_.consistency_ratio * std::max(std::hypot(newer.x, newer.y), std::hypot(older.x, older.y));
                const cv::Point2d dd = newer * (1.0 / windows[h]) - older * (1.0 / (l - windows[h]));
                if (std::hypot(dd.x, dd.y) * std::min(windows[h], l - windows[h]) > tol) steady = false;
                if (!steady) break;
            }
            if (!(s.thresholds[w] > 0)) continue;
            const double mag = std::hypot(v.x, v.y);
            if (mag / l > p_.max_speed) break;
            s.steady[i] = l;
            s.velocity[i] = v * (1.0 / l);  // the longest steady window wins
            s.velocity_sigma[i] = g[i] * s.thresholds[w] / l;
            s.score[i] = std::max(s.score[i], test[i * nw + w] / (g[i] * s.thresholds[w]));
        }
        if (strict && (!steady || seen < p_.parallax_min_chain)) s.score[i] = 0.0;
        s.flag[i] = s.score[i] > 1.0;
    }
    return s;
}

std::vector<uint8_t> MovingObjectDetector::candidates(const Correspondences& m, const Features& cur,
                                                      const cv::Matx33d& registration, const std::vector<uint8_t>& inliers) const {
    return score(m, cur, registration, inliers).flag;
}

bool MovingObjectDetector::diff_box(const cv::Rect2d& seed, double speed, const std::vector<cv::Rect2d>& others,
                                    cv::Rect2d& out, double& strength) const {
    const int avail = static_cast<int>(history_.size()) - 1;
    if (avail < 1) return false;
    const double side = std::max(seed.width, seed.height);
    // Objects are larger than the cluster of their keypoints: the lag moves
    // the object twice the seed's size (its ghosts then clear its current
    // position), as far as diff_max_lag allows.
    const int want = std::clamp(static_cast<int>(std::ceil((2.0 * side + 4.0) / std::max(speed, 0.05))), 2, p_.diff_max_lag);
    const int l2 = std::min(2 * want, avail);
    const int l1 = std::max(1, std::min(want, l2 / 2));
    const double margin = std::max(8.0, side);
    const cv::Rect2d wd = grow(seed, margin) & cv::Rect2d(0, 0, size_.width, size_.height);
    const cv::Rect win(static_cast<int>(std::floor(wd.x)), static_cast<int>(std::floor(wd.y)),
                       static_cast<int>(std::ceil(wd.x + wd.width)) - static_cast<int>(std::floor(wd.x)),
                       static_cast<int>(std::ceil(wd.y + wd.height)) - static_cast<int>(std::floor(wd.y)));
    const cv::Rect clipped = win & cv::Rect(0, 0, size_.width, size_.height);
    if (clipped.width < 6 || clipped.height < 6) return false;

    const cv::Mat cur = history_[0].gray(clipped);
    auto reference = [&](int l, cv::Mat& ref, cv::Mat& valid) { warp_reference(l, clipped, ref, valid); };
    cv::Mat r1, v1, d;
    reference(l1, r1, v1);
    cv::absdiff(cur, r1, d);
    if (l2 > l1) {
        cv::Mat r2, v2, d2;
        reference(l2, r2, v2);
        cv::absdiff(cur, r2, d2);
        d = cv::min(d, d2);
        v1 &= v2;
    }
    d.setTo(0, v1 == 0);

    // Threshold from the ring around the seed (the background of this window).
    const cv::Rect2d inner = grow(seed, 2.0);
    std::vector<double> ring, all;
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
            if (!v1.at<uint8_t>(y, x)) continue;
            const double val = d.at<uint8_t>(y, x);
            all.push_back(val);
            if (!inside(inner, {x + clipped.x + 0.5, y + clipped.y + 0.5})) ring.push_back(val);
        }
    std::vector<double>& stat = ring.size() >= 30 ? ring : all;
    if (stat.size() < 20) return false;
    const double T = std::max(p_.diff_min_level, robust_level(stat, p_.diff_k));
    cv::Mat mask = d > T;
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    if (!others.empty()) {  // clear the others' pixels, then put the seed's own back
        const cv::Rect own = centres_inside(grow(seed, 1.0), clipped);
        const cv::Mat kept = mask(own).clone();
        for (const cv::Rect2d& o : others) mask(centres_inside(o, clipped)).setTo(0);
        if (!own.empty()) {
            cv::Mat back = mask(own);
            kept.copyTo(back);
        }
    }
    cv::Mat labels, stats, centroids;
    const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    // The component overlapping the seed most, and any other that lies
    // mostly inside the seed: not a neighbour that merely touches it.
    const cv::Rect2d touch = grow(seed, 1.0);
    bool any = false;
    cv::Rect2d box;
    std::vector<char> chosen(nl, 0);
    int best = -1;
    double best_overlap = 0.0;
    for (int c = 1; c < nl; ++c) {
        if (stats.at<int>(c, cv::CC_STAT_AREA) < p_.diff_min_area) continue;
        const cv::Rect2d cb(stats.at<int>(c, cv::CC_STAT_LEFT) + clipped.x, stats.at<int>(c, cv::CC_STAT_TOP) + clipped.y,
                            stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
        const double ov = (cb & touch).area();
        if (ov <= 0) continue;
        if (ov > best_overlap) {
            best_overlap = ov;
            best = c;
        }
        if (ov >= 0.5 * cb.area()) chosen[c] = 1;
    }
    if (best > 0) chosen[best] = 1;
    for (int c = 1; c < nl; ++c) {
        if (!chosen[c]) continue;
        const cv::Rect2d cb(stats.at<int>(c, cv::CC_STAT_LEFT) + clipped.x, stats.at<int>(c, cv::CC_STAT_TOP) + clipped.y,
                            stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
        box = any ? unite(box, cb) : cb;
        any = true;
    }
    if (!any) return false;
    // Texture that did not register is not an object: a box much larger than
    // the seed, or one filling the whole window, is refused.
    const double ref_side = std::max(side, 6.0);
    if (box.width > 2.5 * ref_side + 4 || box.height > 2.5 * ref_side + 4) return false;
    double sum = 0.0;
    int cnt = 0;
    for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x)
            if (chosen[labels.at<int>(y, x)] && labels.at<int>(y, x) > 0) {
                sum += d.at<uint8_t>(y, x);
                ++cnt;
            }
    strength = cnt ? sum / cnt / T : 0.0;
    out = box;
    return true;
}

void MovingObjectDetector::warp_reference(int l, const cv::Rect& clipped, cv::Mat& ref, cv::Mat& valid) const {
    // Reference l frames back, warped into this window; invalid outside its frame.
    cv::Matx33d g = history_[1].to_next;
    for (int j = 2; j <= l; ++j) g = g * history_[j].to_next;
    // dst window pixel (u, v) -> frame pixel (u + ox, v + oy) -> reference pixel.
    const cv::Matx33d M = g.inv() * cv::Matx33d(1, 0, clipped.x, 0, 1, clipped.y, 0, 0, 1);
    const bool affine = std::fabs(M(2, 0)) < 1e-12 && std::fabs(M(2, 1)) < 1e-12;
    const cv::Mat ones(history_[l].gray.size(), CV_8U, cv::Scalar(255));
    if (affine) {  // the similarity case: the cheaper warp, same result
        const cv::Matx23d M2(M(0, 0) / M(2, 2), M(0, 1) / M(2, 2), M(0, 2) / M(2, 2), M(1, 0) / M(2, 2),
                             M(1, 1) / M(2, 2), M(1, 2) / M(2, 2));
        cv::warpAffine(history_[l].gray, ref, M2, clipped.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REPLICATE);
        cv::warpAffine(ones, valid, M2, clipped.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                       cv::Scalar(0));
    } else {
        cv::warpPerspective(history_[l].gray, ref, M, clipped.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            cv::BORDER_REPLICATE);
        cv::warpPerspective(ones, valid, M, clipped.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                            cv::BORDER_CONSTANT, cv::Scalar(0));
    }
}

void MovingObjectDetector::scan_frame(const std::vector<cv::Rect2d>& taken, std::vector<ObjectDetection>& out) const {
    const int L = p_.scan_lag;
    if (L < 1 || static_cast<int>(history_.size()) <= 2 * L) return;
    const cv::Rect all(0, 0, size_.width, size_.height);
    cv::Mat r1, v1, r2, v2, d1, d2;
    warp_reference(L, all, r1, v1);
    warp_reference(2 * L, all, r2, v2);
    const cv::Mat& cur = history_[0].gray;
    cv::absdiff(cur, r1, d1);
    cv::absdiff(cur, r2, d2);
    cv::Mat d = cv::min(d1, d2);
    cv::Mat valid = v1 & v2;
    cv::erode(valid, valid, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
    d.setTo(0, valid == 0);
    // Global level from a sample of the valid pixels.
    std::vector<double> sample;
    sample.reserve(static_cast<size_t>(size_.area() / 9 + 1));
    for (int y = 0; y < d.rows; y += 3)
        for (int x = 0; x < d.cols; x += 3)
            if (valid.at<uint8_t>(y, x)) sample.push_back(d.at<uint8_t>(y, x));
    if (sample.size() < 100) return;
    const double T = std::max(p_.diff_min_level, robust_level(sample, p_.diff_k));
    // Edges: the registration error of any reference shows as |grad I| x error.
    cv::Mat gx, gy, grad;
    cv::Sobel(cur, gx, CV_32F, 1, 0, 3, 0.125);
    cv::Sobel(cur, gy, CV_32F, 0, 1, 3, 0.125);
    cv::magnitude(gx, gy, grad);
    cv::dilate(grad, grad, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::Mat df;
    d.convertTo(df, CV_32F);
    cv::Mat mask = df > (grad * p_.scan_edge + T);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::Mat labels, stats, centroids;
    const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<double> sum(static_cast<size_t>(nl), 0.0);
    for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x) {
            const int c = labels.at<int>(y, x);
            if (c > 0) sum[static_cast<size_t>(c)] += d.at<uint8_t>(y, x);
        }
    for (int c = 1; c < nl; ++c) {
        const int area = stats.at<int>(c, cv::CC_STAT_AREA);
        if (area < p_.diff_min_area || area > p_.scan_max_area) continue;
        const cv::Rect2d b(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                           stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
        if (b.width > p_.scan_max_side || b.height > p_.scan_max_side) continue;
        // Compact (people, small vehicles); thin strips are the edges of something larger.
        if (std::max(b.width, b.height) > 3.0 * std::min(b.width, b.height)) continue;
        // Not on the frame's edge (partly visible objects, warp borders).
        if (b.x < 2 || b.y < 2 || b.x + b.width > size_.width - 2 || b.y + b.height > size_.height - 2) continue;
        bool near = false;
        for (const auto& t : taken) near = near || (grow(t, 2.0) & b).area() > 0;
        if (near) continue;
        ObjectDetection o;
        o.box = b;
        o.refined = true;
        o.points = 0;
        o.score = sum[static_cast<size_t>(c)] / area / T;
        out.push_back(o);
    }
}

FrameDetections MovingObjectDetector::process(int64_t index, const Correspondences& m, const Features& cur,
                                              const cv::Mat& gray, const cv::Matx33d& motion, bool motion_ok,
                                              const std::vector<uint8_t>& inliers) {
    FrameDetections out;
    out.candidate.assign(m.prev.size(), 0);
    const size_t hist_cap = static_cast<size_t>(2 * p_.diff_max_lag + 1);

    // Frame history for the frame difference.
    if (!motion_ok) history_.clear();
    else if (!history_.empty()) history_.front().to_next = motion;
    Past now;
    cv::GaussianBlur(gray, now.gray, cv::Size(3, 3), 0.8);
    history_.push_front(std::move(now));
    while (history_.size() > hist_cap) history_.pop_back();

    std::vector<Chain> next_chains(cur.keypoints.size());
    if (!motion_ok) {
        tracker_.predict(index, cv::Matx33d::eye(), false);
        tracker_.update({});
        out.tracks = tracker_.tracks();
        chains_ = std::move(next_chains);
        memory_.clear();
        return out;
    }
    const cv::Matx33d& A = motion;
    Scored sc = score(m, cur, A, inliers);
    out.candidate = sc.flag;
    out.thresholds = sc.thresholds;

    // Regions.
    std::vector<CandidatePoint> pts;
    std::vector<int> match_of;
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
        match_of.push_back(static_cast<int>(i));
    }
    std::vector<ObjectDetection> dets;
    for (const auto& cl : cluster_candidates(pts, p_.cluster)) {
        // Enough keypoints, or one that has moved steadily for a while (a
        // mismatch does not: its chain jumps).
        bool lone_ok = false;
        for (int i : cl)
            lone_ok = lone_ok || (pts[i].steady >= p_.single_point_frames && pts[i].score >= p_.single_point_score);
        if (static_cast<int>(cl.size()) < p_.min_points && !lone_ok) continue;
        ObjectDetection d;
        std::vector<double> vx, vy;
        bool first = true;
        for (int i : cl) {
            const double h = std::max(0.5 * p_.min_box, 0.5 * p_.keypoint_extent * pts[i].size);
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
        d.lone = static_cast<int>(cl.size()) < p_.min_points;
        dets.push_back(d);
    }
    // Frame-difference refinement of small regions.
    if (p_.refine)
        for (auto& d : dets) {
            if (std::max(d.box.width, d.box.height) > p_.refine_max_size) continue;
            cv::Rect2d b;
            double strength = 0.0;
            if (diff_box(d.box, std::hypot(d.velocity.x, d.velocity.y), {}, b, strength)) {
                d.box = b;
                d.refined = true;
            }
        }
    // A lone keypoint is an object only where the frame difference agrees.
    dets.erase(std::remove_if(dets.begin(), dets.end(), [](const ObjectDetection& d) { return d.lone && !d.refined; }),
               dets.end());
    // Merge regions that are one object seen twice.
    for (bool merged = true; merged;) {
        merged = false;
        for (size_t i = 0; i < dets.size() && !merged; ++i)
            for (size_t j = i + 1; j < dets.size() && !merged; ++j) {
                // Overlapping, or almost touching: parts of one object. Farther
                // apart (up to a share of the larger region's size) when
                // they move closely alike: fragments of one large object.
                const bool close = overlap_of_smaller(grow(dets[i].box, p_.merge_gap), grow(dets[j].box, p_.merge_gap)) > 0.0;
                const double side = std::max({dets[i].box.width, dets[i].box.height, dets[j].box.width, dets[j].box.height});
                const double fgap = 0.5 * std::min(p_.fragment_gap_max, p_.fragment_gap_ratio * side);
                const bool fragment = !close && dets[i].points >= p_.min_points && dets[j].points >= p_.min_points &&
                                      fgap > p_.merge_gap &&
                                      overlap_of_smaller(grow(dets[i].box, fgap), grow(dets[j].box, fgap)) > 0.0;
                if (!close && !fragment) continue;
                const cv::Point2d dv = dets[i].velocity - dets[j].velocity;
                const double vmax = std::max(std::hypot(dets[i].velocity.x, dets[i].velocity.y),
                                             std::hypot(dets[j].velocity.x, dets[j].velocity.y));
                const double share = fragment ? 0.5 : 1.0;
                if (std::hypot(dv.x, dv.y) > share * (std::max(p_.cluster.velocity_tolerance, 2.0 * (dets[i].velocity_sigma + dets[j].velocity_sigma)) +
                                                      p_.cluster.velocity_ratio * vmax))
                    continue;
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
    for (auto& d : dets) {  // smallest box
        if (d.box.width < p_.min_box) { d.box.x -= 0.5 * (p_.min_box - d.box.width); d.box.width = p_.min_box; }
        if (d.box.height < p_.min_box) { d.box.y -= 0.5 * (p_.min_box - d.box.height); d.box.height = p_.min_box; }
    }

    // Tracking, with a frame-difference search around tracks nothing fed.
    // The search keeps the other confirmed tracks (those not overlapping this
    // one by 30 %) out of the box: a person beside a vehicle is not the vehicle.
    tracker_.predict(index, A, true);
    const std::vector<TrackView> predicted = tracker_.tracks();
    auto others_of = [&](const TrackView& self) {
        std::vector<cv::Rect2d> o;
        for (const TrackView& t : predicted)
            if (t.confirmed && t.key != self.key && overlap_of_smaller(t.box, self.box) <= 0.3) o.push_back(t.box);
        return o;
    };
    if (p_.track_search)
        for (const TrackView& t : predicted) {
            if (!t.confirmed || t.since_keypoints > p_.search_frames) continue;
            if (std::max(t.box.width, t.box.height) > p_.refine_max_size) continue;
            bool fed = false;
            for (const auto& d : dets) fed = fed || box_iou(d.box, t.box) > 0.05 || overlap_of_smaller(d.box, t.box) > 0.3;
            if (fed) continue;
            cv::Rect2d b;
            double strength = 0.0;
            if (diff_box(t.box, std::hypot(t.velocity.x, t.velocity.y), others_of(t), b, strength) && strength > 1.2 &&
                b.area() <= 4.0 * t.box.area() + 16.0 && 4.0 * b.area() + 16.0 >= t.box.area()) {
                ObjectDetection d;
                d.box = b;
                d.refined = true;
                d.score = strength;
                dets.push_back(d);
            }
        }
    if (p_.scan && p_.refine) {
        std::vector<cv::Rect2d> taken;
        for (const auto& d : dets) taken.push_back(d.box);
        // Tracks fed by keypoints and tracks larger than a scan blob: their
        // own parts are not new objects. Small tracks the scan itself feeds stay open.
        // Their ghosts too: the box swept back over the 2L frames the scan looks at.
        for (const TrackView& t : tracker_.tracks())
            if (t.since_keypoints <= 2 || std::max(t.box.width, t.box.height) > p_.scan_max_side) {
                const cv::Point2d back = t.velocity * (-2.0 * p_.scan_lag);
                taken.push_back(unite(t.box, cv::Rect2d(t.box.x + back.x, t.box.y + back.y, t.box.width, t.box.height)));
            }
        // Static structure whose parallax shows in the scan's frame difference.
        const double reach = 2.0 * p_.scan_lag;
        for (size_t i = 0; i < m.cur.size(); ++i)
            if (!sc.flag[i] && sc.along_rate[i] * reach > p_.scan_parallax) {
                const double h = std::max(4.0, 0.5 * sc.along_rate[i] * reach);
                taken.emplace_back(m.cur[i].x + 0.5 - h, m.cur[i].y + 0.5 - h, 2 * h, 2 * h);
            }
        scan_frame(taken, dets);
    }
    std::vector<TrackDetection> tdets;
    for (const auto& d : dets) {
        TrackDetection t;
        t.box = d.box;
        t.has_velocity = d.has_velocity && d.points >= 1;
        t.velocity = d.velocity;
        t.velocity_sigma = d.velocity_sigma;
        t.keypoints = d.points > 0;
        t.confidence = std::clamp(0.3 + 0.1 * d.points + 0.1 * d.score, 0.0, 1.0);
        tdets.push_back(t);
    }
    tracker_.update(tdets);
    out.detections = std::move(dets);
    out.tracks = tracker_.tracks();

    // Remembered object regions for the next frame's camera estimate.
    memory_.clear();
    for (const auto& t : out.tracks)
        if (t.confirmed || t.hits >= 2) memory_.push_back(t.box);

    // Chains for the next frame.
    const int W = std::max(1, p_.chain_frames);
    for (size_t i = 0; i < m.prev.size(); ++i) {
        const int ck = m.cur_index[i];
        if (ck < 0 || ck >= static_cast<int>(next_chains.size())) continue;
        Chain& c = next_chains[ck];
        c.past.clear();
        c.past.push_back(apply(A, m.prev[i]));
        const int pk = m.prev_index[i];
        if (pk >= 0 && pk < static_cast<int>(chains_.size()))
            for (const auto& q : chains_[pk].past) {
                if (static_cast<int>(c.past.size()) >= W) break;
                c.past.push_back(apply(A, q));
            }
        c.moving = sc.flag[i] != 0;
    }
    chains_ = std::move(next_chains);
    return out;
}

// ---------------------------------------------------------------------------

struct StabilizedObjectDetector::Impl {
    MovingObjectParams params;
    cv::Size frame_size, analysis_size;
    std::unique_ptr<FeatureDetector> detector;
    double ratio = 0.8;
    bool register_frames = false;
    SimilarityModel model;
    Features prev;
    int64_t last = -2;
    MovingObjectDetector objects;
    std::vector<TrackView> last_tracks;
    Impl(const MovingObjectParams& p, cv::Size fs, cv::Size as) : params(p), frame_size(fs), analysis_size(as), objects(p, as) {}
};

StabilizedObjectDetector::StabilizedObjectDetector(const MovingObjectParams& p, cv::Size frame_size, int analysis_width,
                                                   const std::string& detector, const DetectorParams& dp, double ratio,
                                                   const std::string& registration) {
    if (frame_size.width < 1 || frame_size.height < 1) throw std::invalid_argument("frame size must be positive");
    if (registration != "identity" && registration != "similarity")
        throw std::invalid_argument("unknown registration '" + registration + "' (identity|similarity)");
    cv::Size as = frame_size;
    if (analysis_width > 0 && frame_size.width > analysis_width)
        as = {analysis_width,
              std::max(1, static_cast<int>(std::lround(frame_size.height * double(analysis_width) / frame_size.width)))};
    impl_ = std::make_unique<Impl>(p, frame_size, as);
    impl_->detector = make_feature_detector(detector, dp);
    if (!impl_->detector) throw std::invalid_argument("unknown feature detector '" + detector + "'");
    impl_->ratio = ratio;
    impl_->register_frames = registration == "similarity";
    fx_ = double(frame_size.width) / as.width;
    fy_ = double(frame_size.height) / as.height;
}

StabilizedObjectDetector::~StabilizedObjectDetector() = default;

void StabilizedObjectDetector::push(const cv::Mat& frame, int64_t index) {
    Impl& s = *impl_;
    if (frame.size() != s.frame_size || frame.depth() != CV_8U) throw std::invalid_argument("frame does not match");
    cv::Mat gray, small;
    switch (frame.channels()) {
        case 1: gray = frame; break;
        case 3: cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY); break;
        case 4: cv::cvtColor(frame, gray, cv::COLOR_RGBA2GRAY); break;
        default: throw std::invalid_argument("unsupported channel count");
    }
    if (s.analysis_size != s.frame_size) cv::resize(gray, small, s.analysis_size, 0, 0, cv::INTER_AREA);
    else small = gray.clone();
    Features f = s.detector->detect(small);
    Correspondences m;
    Similarity motion;
    bool ok = false;
    std::vector<uint8_t> inliers;
    if (index == s.last + 1 && !s.prev.keypoints.empty()) {
        m = match_ratio(s.prev, f, s.ratio);
        inliers.assign(m.prev.size(), 1);
        ok = true;
        if (s.register_frames) {
            const cv::Point2d ca((s.analysis_size.width - 1) * 0.5, (s.analysis_size.height - 1) * 0.5);
            std::vector<cv::Point2d> src(m.prev.size()), dst(m.cur.size());
            for (size_t i = 0; i < src.size(); ++i) {
                src[i] = m.prev[i] - ca;
                dst[i] = m.cur[i] - ca;
            }
            const RansacResult fit = ransac_fit(s.model, src, dst, RansacParams{});
            ok = fit.ok;
            motion = fit.model;
            inliers = fit.inliers;
        }
    }
    s.last_tracks = s.objects.process(index, m, f, small, s.objects.pixel(motion), ok, inliers).tracks;
    s.prev = std::move(f);
    s.last = index;
}

std::vector<std::pair<int, cv::Rect2d>> StabilizedObjectDetector::current() const {
    std::vector<std::pair<int, cv::Rect2d>> out;
    for (const TrackView& t : impl_->last_tracks)
        if (t.confirmed && t.travel >= impl_->params.tracker.min_travel)
            out.emplace_back(t.id, scale_box(t.box, fx_, fy_));
    return out;
}

std::vector<FinishedTrack> StabilizedObjectDetector::finish() {
    std::vector<FinishedTrack> t = impl_->objects.finish();
    for (auto& tr : t)
        for (auto& p : tr.points) p.box = scale_box(p.box, fx_, fy_);
    return t;
}

}  // namespace aerostab
