#include "aerostab/parallax.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

namespace aerostab {

namespace {

cv::Vec3d normalized(cv::Vec3d v) {
    const double n = cv::norm(v);
    return n > 0 ? v * (1.0 / n) : v;
}

// Line through w and c (homogeneous): its dot product with a point e is the
// 2-D cross product of the residual c - w with the direction from w to e.
cv::Vec3d residual_line(cv::Point2d w, cv::Point2d c) {
    return cv::Vec3d(w.x, w.y, 1.0).cross(cv::Vec3d(c.x, c.y, 1.0));
}

// Cells of the frame grid holding the points sig[j] with in[j].
int cells_of(const std::vector<cv::Point2d>& pts, const std::vector<int>& sig, const std::vector<uint8_t>& in,
             cv::Size frame) {
    bool cell[kFrameCells * kFrameCells] = {};
    for (size_t j = 0; j < sig.size(); ++j)
        if (in[j]) cell[frame_cell(pts[sig[j]], frame)] = true;
    return static_cast<int>(std::count(std::begin(cell), std::end(cell), true));
}

// The points offered (all where `use` is empty) whose residual is
// significant; fit.tried when they are enough and spread over the frame for
// a fit. Depth shows all over the frame; a few movers (even a large one) do not.
std::vector<int> significant_residuals(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur,
                                       const std::vector<uint8_t>& use, cv::Size frame, const EpipoleParams& p,
                                       EpipoleFit& fit) {
    std::vector<int> sig;
    int offered = 0;
    for (size_t i = 0; i < warped.size(); ++i) {
        if (!use.empty() && !use[i]) continue;
        ++offered;
        const cv::Point2d r = cur[i] - warped[i];
        if (std::hypot(r.x, r.y) > p.min_residual) sig.push_back(static_cast<int>(i));
    }
    fit.significant = static_cast<int>(sig.size());
    if (fit.significant < p.min_significant || fit.significant < p.min_significant_share * offered) return sig;
    const std::vector<uint8_t> all(sig.size(), 1);
    fit.tried = cells_of(cur, sig, all, frame) >= p.min_cells;
    return sig;
}

}  // namespace

int frame_cell(cv::Point2d q, cv::Size frame) {
    const int cx = std::clamp(static_cast<int>(kFrameCells * q.x / std::max(1, frame.width)), 0, kFrameCells - 1);
    const int cy = std::clamp(static_cast<int>(kFrameCells * q.y / std::max(1, frame.height)), 0, kFrameCells - 1);
    return cy * kFrameCells + cx;
}

ParallaxSplit split_residual(const cv::Vec3d& e, cv::Point2d warped, cv::Point2d cur) {
    const cv::Point2d r = cur - warped;
    // Direction from the warped point towards the epipole (also at infinity).
    const cv::Point2d d(e[0] - e[2] * warped.x, e[1] - e[2] * warped.y);
    const double dn = std::hypot(d.x, d.y);
    ParallaxSplit s;
    if (!(dn > 1e-12)) {  // at the epipole: parallax vanishes there, so all of it is motion
        s.across = std::hypot(r.x, r.y);
        return s;
    }
    s.along = (r.x * d.x + r.y * d.y) / dn;
    s.across = std::fabs(r.x * d.y - r.y * d.x) / dn;
    return s;
}

ParallaxSplit split_residual(const EpipoleFit& f, cv::Point2d warped, cv::Point2d cur) {
    if (!f.general) return split_residual(f.e, warped, cur);
    const cv::Vec3d l = f.F * cv::Vec3d(warped.x, warped.y, 1.0);
    const double ln = std::hypot(l[0], l[1]);
    const cv::Point2d r = cur - warped;
    ParallaxSplit s;
    if (!(ln > 1e-12)) {
        s.across = std::hypot(r.x, r.y);
        return s;
    }
    s.across = std::fabs(l.dot(cv::Vec3d(cur.x, cur.y, 1.0))) / ln;
    s.along = (r.x * l[1] - r.y * l[0]) / ln;  // signed along the line's direction
    return s;
}

// True when the fit's supporting residuals all move alike: one object in a
// straight line, not parallax of many heights.
static bool coherent_support(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur,
                             const std::vector<int>& sig, const std::vector<uint8_t>& in, const EpipoleParams& p) {
    std::vector<double> rx, ry;
    for (size_t j = 0; j < sig.size(); ++j)
        if (in[j]) rx.push_back(cur[sig[j]].x - warped[sig[j]].x), ry.push_back(cur[sig[j]].y - warped[sig[j]].y);
    if (rx.empty()) return false;
    std::vector<double> sx = rx, sy = ry;
    std::nth_element(sx.begin(), sx.begin() + sx.size() / 2, sx.end());
    std::nth_element(sy.begin(), sy.begin() + sy.size() / 2, sy.end());
    const double mx = sx[sx.size() / 2], my = sy[sy.size() / 2];
    const double tol = std::max(p.coherent_floor, p.coherent_tolerance * std::hypot(mx, my));
    size_t alike = 0;
    for (size_t j = 0; j < rx.size(); ++j) alike += std::hypot(rx[j] - mx, ry[j] - my) < tol;
    return alike >= p.max_coherent_share * rx.size();
}

EpipoleFit fit_fundamental(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur, cv::Size frame,
                           const EpipoleParams& p) {
    EpipoleFit fit;
    const std::vector<int> sig = significant_residuals(warped, cur, {}, frame, p, fit);
    if (!fit.tried) return fit;
    std::vector<cv::Point2f> a(warped.size()), b(cur.size());
    for (size_t i = 0; i < warped.size(); ++i) a[i] = warped[i], b[i] = cur[i];
    cv::Mat F, inlier;
    try {
        // OpenCV's RANSAC seeds its own generator: the same points give the same F.
        F = cv::findFundamentalMat(a, b, cv::FM_RANSAC, p.fundamental_threshold, 0.99, 500, inlier);
        if (F.rows != 3 || F.cols != 3) return fit;  // degenerate (or several solutions)
        // RANSAC's F comes from 7 points and is off by up to its threshold;
        // the 8-point solution on all its inliers is the least-squares one.
        std::vector<cv::Point2f> ia, ib;
        for (size_t i = 0; i < a.size(); ++i)
            if (inlier.at<uint8_t>(static_cast<int>(i))) ia.push_back(a[i]), ib.push_back(b[i]);
        if (ia.size() >= 8) {
            const cv::Mat R = cv::findFundamentalMat(ia, ib, cv::FM_8POINT);
            if (R.rows == 3 && R.cols == 3) F = R;
        }
    } catch (const cv::Exception&) {
        return fit;
    }
    F.convertTo(cv::Mat(3, 3, CV_64F, fit.F.val), CV_64F);
    fit.general = true;
    cv::SVD svd(cv::Mat(fit.F.t()), cv::SVD::FULL_UV);
    fit.e = cv::Vec3d(svd.vt.at<double>(2, 0), svd.vt.at<double>(2, 1), svd.vt.at<double>(2, 2));
    std::vector<uint8_t> in(sig.size(), 0);
    for (size_t j = 0; j < sig.size(); ++j) {
        const ParallaxSplit s = split_residual(fit, warped[sig[j]], cur[sig[j]]);
        in[j] = s.across < p.tolerance + p.angle_tolerance * std::fabs(s.along);
        fit.support += in[j];
    }
    fit.cells = cells_of(cur, sig, in, frame);
    fit.ok = fit.support >= p.min_support_share * fit.significant && fit.cells >= p.min_cells;
    if (fit.ok) {  // as in fit_epipole
        fit.coherent = coherent_support(warped, cur, sig, in, p);
        fit.ok = !fit.coherent;
    }
    return fit;
}

EpipoleFit fit_epipole(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur,
                       const std::vector<uint8_t>& use, cv::Size frame, const EpipoleParams& p) {
    EpipoleFit fit;
    const std::vector<int> sig = significant_residuals(warped, cur, use, frame, p, fit);
    if (!fit.tried) return fit;

    std::vector<cv::Vec3d> lines(sig.size());
    std::vector<cv::Point2d> w(sig.size()), r(sig.size());
    for (size_t j = 0; j < sig.size(); ++j) {
        lines[j] = residual_line(warped[sig[j]], cur[sig[j]]);
        w[j] = warped[sig[j]];
        r[j] = cur[sig[j]] - warped[sig[j]];
    }
    // The test of split_residual (across < tolerance + angle_tolerance x
    // |along|) multiplied through by |d|, the distance term squared only where
    // both sides are positive: no square root per point. This loop runs
    // 150 x (windows) x (points) times a frame: it was 12% of pass 1 on a
    // depth clip.
    const double t2 = p.tolerance * p.tolerance;
    auto support_of = [&](const cv::Vec3d& e, std::vector<uint8_t>* in) {
        int n = 0;
        for (size_t j = 0; j < sig.size(); ++j) {
            const double dx = e[0] - e[2] * w[j].x, dy = e[1] - e[2] * w[j].y;
            const double d2 = dx * dx + dy * dy;
            bool ok;
            if (!(d2 > 1e-24)) {  // at the epipole: all of the residual is across
                ok = r[j].x * r[j].x + r[j].y * r[j].y < t2;
            } else {
                const double across = std::fabs(r[j].x * dy - r[j].y * dx);  // x |d|
                const double along = std::fabs(r[j].x * dx + r[j].y * dy);   // x |d|
                const double lhs = across - p.angle_tolerance * along;
                ok = lhs < 0 || lhs * lhs < t2 * d2;
            }
            n += ok;
            if (in) (*in)[j] = ok;
        }
        return n;
    };
    // Fixed seed: the same residuals give the same epipole.
    std::mt19937_64 rng(0x5eed);
    std::uniform_int_distribution<size_t> pick(0, sig.size() - 1);
    cv::Vec3d best;
    int best_n = -1;
    for (int it = 0; it < p.iterations; ++it) {
        const size_t a = pick(rng), b = pick(rng);
        if (a == b) continue;
        const cv::Vec3d e = normalized(lines[a].cross(lines[b]));
        if (cv::norm(e) == 0) continue;
        const int n = support_of(e, nullptr);
        if (n > best_n) best_n = n, best = e;
    }
    if (best_n < 2) return fit;
    // Least squares on the supporting lines, weighted so that each term is the
    // point's distance across its epipolar line (two rounds).
    std::vector<uint8_t> in(sig.size(), 0);
    for (int round = 0; round < 2; ++round) {
        support_of(best, &in);
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        int n = 0;
        for (size_t j = 0; j < sig.size(); ++j) {
            if (!in[j]) continue;
            const cv::Point2d w = warped[sig[j]];
            const double dn = std::hypot(best[0] - best[2] * w.x, best[1] - best[2] * w.y);
            if (!(dn > 1e-12)) continue;
            const Eigen::Vector3d l(lines[j][0] / dn, lines[j][1] / dn, lines[j][2] / dn);
            M += l * l.transpose();
            ++n;
        }
        if (n < 3) break;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
        const Eigen::Vector3d v = es.eigenvectors().col(0);
        const cv::Vec3d e = normalized(cv::Vec3d(v(0), v(1), v(2)));
        if (support_of(e, nullptr) < support_of(best, nullptr)) break;
        best = e;
    }
    fit.e = best;
    fit.support = support_of(best, &in);
    fit.cells = cells_of(cur, sig, in, frame);
    fit.ok = fit.support >= p.min_support_share * fit.significant && fit.cells >= p.min_cells;
    // One large object moving in a straight line also puts its residuals on
    // lines through a common point (at infinity), but all alike; structure
    // at different heights has parallax of many sizes.
    if (fit.ok) {
        fit.coherent = coherent_support(warped, cur, sig, in, p);
        fit.ok = !fit.coherent;
    }
    return fit;
}

PatchMotion classify_patch_motion(const EpipoleFit& f, int sign, cv::Point2d at, const cv::Mat& costs, int radius,
                                  const EpipoleParams& p, cv::Point2d ring_shift) {
    if (costs.type() != CV_32F || costs.rows != 2 * radius + 1 || costs.cols != 2 * radius + 1) return PatchMotion::unknown;
    double best = INFINITY, line = INFINITY, worst = 0.0;
    for (int y = 0; y < costs.rows; ++y)
        for (int x = 0; x < costs.cols; ++x) {
            const double c = costs.at<float>(y, x);
            best = std::min(best, c), worst = std::max(worst, c);
            const cv::Point2d u = cv::Point2d(x - radius, y - radius) - ring_shift;
            const ParallaxSplit s = split_residual(f.e, at - u, at);
            const bool on_line = s.across <= p.patch_tolerance + p.angle_tolerance * std::fabs(s.along) &&
                                 (sign == 0 || sign * s.along >= -p.patch_tolerance);
            if (on_line) line = std::min(line, c);
        }
    if (!(worst - best > 2.0 * p.patch_cost_floor)) return PatchMotion::unknown;  // no texture to tell by
    return line <= p.patch_cost_ratio * best + p.patch_cost_floor ? PatchMotion::parallax : PatchMotion::motion;
}

}  // namespace aerostab
