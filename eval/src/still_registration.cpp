#include "aeroeval/still_registration.hpp"

#include "aeroeval/content_mask.hpp"
#include "aeroeval/homography_fit.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace aeroeval {
namespace {

using Features = StillRegistrar::Features;

// Downscale factor so the longer side is at most max_side (1 = no change).
double factorFor(cv::Size s, int max_side) {
    const int side = std::max(s.width, s.height);
    if (max_side <= 0 || side <= max_side) return 1.0;
    return double(max_side) / side;
}

// Localisation error of a SIFT keypoint (px at its detection resolution) as a
// function of its diameter: measured on noise-free synthetic renders of
// aero1.jpg at view scales 0.53 and 1.04, per-axis RMS against the truth was
// 0.07 (size 1-2), 0.11-0.14 (2-4), 0.17-0.19 (4-8), 0.27-0.31 (8-16),
// 0.48-0.54 (16-32) px.
double siftSigma(float size) { return 0.05 + 0.02 * size; }

Features detect(const cv::Mat& gray, double f, int nfeatures) {
    cv::Mat img = gray;
    if (f < 1.0) cv::resize(gray, img, cv::Size(), f, f, cv::INTER_AREA);
    const cv::Mat mask = contentMask(img);
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(nfeatures);
    std::vector<cv::KeyPoint> kp;
    Features d;
    sift->detectAndCompute(img, mask, kp, d.desc);
    // OpenCV's SIFT detects on a 2x bilinear upsampling of the image and
    // reports pt_up * 0.5; in the pixel-centre convention the upsampled pixel
    // j sits at (j + 0.5) / 2 - 0.5, so every keypoint is +0.25 px off. The
    // offset does not cancel between still and frame when their scales
    // differ (the error is 0.25 * (1 - scale) px), so it is removed here.
    constexpr double kSiftOffset = 0.25;
    // INTER_AREA with factor f: pixel centre i of the small image is at (i + 0.5) / f - 0.5.
    const double fx = double(img.cols) / gray.cols, fy = double(img.rows) / gray.rows;
    d.factor = std::sqrt(fx * fy);
    d.pts.reserve(kp.size());
    d.size.reserve(kp.size());
    for (const cv::KeyPoint& k : kp) {
        d.size.push_back(k.size);
        d.pts.emplace_back(float((k.pt.x - kSiftOffset + 0.5) / fx - 0.5),
                           float((k.pt.y - kSiftOffset + 0.5) / fy - 0.5));
    }
    return d;
}

struct Pair {
    int query = -1, train = -1;
};

// 2-NN with the ratio test over all of `train`.
std::vector<Pair> matchAll(const cv::Mat& query, const cv::Mat& train, double ratio) {
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(query, train, knn, 2);
    std::vector<Pair> out;
    for (const auto& m : knn)
        if (m.size() == 2 && m[0].distance < ratio * m[1].distance) out.push_back({m[0].queryIdx, m[0].trainIdx});
    return out;
}

}  // namespace

cv::Mat toGray(const cv::Mat& img) {
    if (img.empty()) throw std::invalid_argument("toGray: empty image");
    if (img.depth() != CV_8U) throw std::invalid_argument("toGray: expected 8-bit image");
    if (img.channels() == 1) return img;
    cv::Mat g;
    cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    return g;
}

StillRegistrar::StillRegistrar(const cv::Mat& still, const StillRegOptions& opt) : opt_(opt) {
    const cv::Mat gray = toGray(still);
    still_size_ = gray.size();
    Features d = detect(gray, factorFor(gray.size(), opt.still_max_side), opt.still_features);
    still_pts_ = std::move(d.pts);
    still_desc_ = d.desc;
    grid_w_ = int(std::ceil(still_size_.width / cell_)) + 1;
    grid_h_ = int(std::ceil(still_size_.height / cell_)) + 1;
    grid_.assign(size_t(grid_w_) * grid_h_, {});
    for (size_t i = 0; i < still_pts_.size(); ++i) {
        const int cx = std::clamp(int(still_pts_[i].x / cell_), 0, grid_w_ - 1);
        const int cy = std::clamp(int(still_pts_[i].y / cell_), 0, grid_h_ - 1);
        grid_[size_t(cy) * grid_w_ + cx].push_back(int(i));
    }
    if (opt.flow_refine) pyramid_ = StillPyramid(gray);
}

namespace {

// The still's keypoints as guided matching searches them.
struct StillIndex {
    const std::vector<cv::Point2f>& pts;  // world coordinates
    const cv::Mat& desc;
    const std::vector<std::vector<int>>& grid;  // cell -> keypoint indices
    int grid_w, grid_h;
    double cell;
};

// Guided matching: the still's keypoints within `radius` (world px) of
// where `inv` puts each frame keypoint, through the ratio test.
std::vector<Pair> guidedPairs(const Features& d, const Mat3& inv, double radius, const StillIndex& still, double ratio) {
    std::vector<Pair> pairs;
    const double r2 = radius * radius;
    const int len = still.desc.cols;
    for (size_t q = 0; q < d.pts.size(); ++q) {
        const cv::Point2d w = apply(inv, cv::Point2d(d.pts[q]));
        const int x0 = std::max(0, int((w.x - radius) / still.cell));
        const int x1 = std::min(still.grid_w - 1, int((w.x + radius) / still.cell));
        const int y0 = std::max(0, int((w.y - radius) / still.cell));
        const int y1 = std::min(still.grid_h - 1, int((w.y + radius) / still.cell));
        float best = std::numeric_limits<float>::max(), second = best;
        int best_i = -1;
        const float* qd = d.desc.ptr<float>(int(q));
        for (int cy = y0; cy <= y1; ++cy)
            for (int cx = x0; cx <= x1; ++cx)
                for (int i : still.grid[size_t(cy) * still.grid_w + cx]) {
                    const double dx = still.pts[i].x - w.x, dy = still.pts[i].y - w.y;
                    if (dx * dx + dy * dy > r2) continue;
                    const float dist = cv::hal::normL2Sqr_(qd, still.desc.ptr<float>(i), len);
                    if (dist < best) {
                        second = best;
                        best = dist;
                        best_i = i;
                    } else if (dist < second) {
                        second = dist;
                    }
                }
        // Squared distances: the ratio applies squared.
        if (best_i >= 0 && second < std::numeric_limits<float>::max() && best < ratio * ratio * second)
            pairs.push_back({int(q), best_i});
    }
    return pairs;
}

}  // namespace

bool StillRegistrar::fit(const Features& d, const Mat3* prior, Registration& r) const {
    const double f = d.factor;
    std::vector<Pair> pairs;
    if (prior) {
        // Guided: candidates within the radius of the prior's prediction.
        const Mat3 p = normalised(*prior);
        const double scale = std::sqrt(std::abs(p(0, 0) * p(1, 1) - p(0, 1) * p(1, 0)));
        if (!(scale > 1e-3)) return false;
        const StillIndex still{still_pts_, still_desc_, grid_, grid_w_, grid_h_, cell_};
        pairs = guidedPairs(d, prior->inv(), opt_.guided_radius_px / scale, still, opt_.ratio);
    } else {
        pairs = matchAll(d.desc, still_desc_, opt_.ratio);
    }
    std::vector<cv::Point2f> src, dst;  // world -> frame
    std::vector<double> sigma;          // expected error of the pair, full-res frame px
    for (const Pair& m : pairs) {
        src.push_back(still_pts_[m.train]);
        dst.push_back(d.pts[m.query]);
        sigma.push_back(siftSigma(d.size[m.query]) / f);
    }
    r.matches = int(src.size());
    if (r.matches < std::max(4, opt_.min_inliers)) {
        r.reason = "too few matches (" + std::to_string(r.matches) + ")";
        return false;
    }
    // Thresholds are given at detection resolution; the fit runs in full-res frame px.
    const double ransac = opt_.ransac_px / f, refine = opt_.refine_px / f;
    cv::Mat inl;
    cv::Mat Hm = cv::findHomography(src, dst, cv::RANSAC, ransac, inl, 4000, 0.999);
    if (Hm.empty()) {
        r.reason = "RANSAC found no homography";
        return false;
    }
    Mat3 H = fromMat(Hm);
    // Weighted re-fit on the pairs within max(refine, 3 sigma) (capped at the
    // RANSAC threshold) of the current model, weights 1 / sigma^2; twice, the
    // second time with the gate re-evaluated on the refined model.
    std::vector<cv::Point2d> s2, d2;
    std::vector<double> w2;
    auto gate = [&](size_t i) { return std::min(ransac, std::max(refine, 3.0 * sigma[i])); };
    auto collect = [&](const Mat3& M) {
        s2.clear();
        d2.clear();
        w2.clear();
        for (size_t i = 0; i < src.size(); ++i) {
            const cv::Point2d q = apply(M, cv::Point2d(src[i]));
            if (cv::norm(q - cv::Point2d(dst[i])) <= gate(i)) {
                s2.emplace_back(src[i]);
                d2.emplace_back(dst[i]);
                w2.push_back(1.0 / (sigma[i] * sigma[i]));
            }
        }
    };
    for (int pass = 0; pass < 2; ++pass) {
        collect(H);
        if (int(s2.size()) < std::max(4, opt_.min_inliers)) break;
        H = refineHomography(s2, d2, w2, H);
    }
    H = normalised(H);
    // Final inliers and reprojection RMS (unweighted).
    collect(H);
    double ss = 0;
    for (size_t i = 0; i < s2.size(); ++i) {
        const cv::Point2d e = apply(H, s2[i]) - d2[i];
        ss += e.dot(e);
    }
    const int cnt = int(s2.size());
    r.inliers = cnt;
    r.rms_px = cnt ? std::sqrt(ss / cnt) : 0.0;
    r.world_to_frame = H;
    if (cnt < opt_.min_inliers) {
        r.reason = "too few inliers (" + std::to_string(cnt) + ")";
        return false;
    }
    // A guided match must also explain a fair share of its pairs (a wrong
    // prior gives few, scattered pairs).
    if (prior && cnt < 0.3 * r.matches) {
        r.reason = "guided matching inconsistent";
        return false;
    }
    // Sanity: orientation-preserving, sane scale, not wildly projective.
    const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
    if (!(det > 1e-4 && det < 1e4) || std::abs(H(2, 0)) > 0.01 || std::abs(H(2, 1)) > 0.01) {
        r.reason = "degenerate homography";
        return false;
    }
    return true;
}

Registration StillRegistrar::registerFrame(const cv::Mat& frame, const Mat3* prior) const {
    Registration r;
    const cv::Mat gray = toGray(frame);
    const Features d = detect(gray, factorFor(gray.size(), opt_.frame_max_side), opt_.frame_features);
    r.keypoints = int(d.pts.size());
    if (d.pts.size() < 4 || still_pts_.size() < 4) {
        r.reason = "too few keypoints";
        return r;
    }
    bool ok = false;
    if (prior) {
        ok = fit(d, prior, r);
        r.guided = ok;
    }
    if (!ok) {
        const int kp = r.keypoints;
        r = Registration();
        r.keypoints = kp;
        ok = fit(d, nullptr, r);
    }
    if (!ok) return r;
    r.ok = true;
    if (opt_.flow_refine) {
        const FlowRefineResult fr = refineByFlow(gray, pyramid_, r.world_to_frame, opt_.flow);
        // Keep the refinement only when it is a small correction (it starts
        // from a good estimate; a large change means it locked onto something else).
        if (fr.ok && fr.correction_px < 2.0) {
            r.refined = true;
            r.world_to_frame = fr.world_to_frame;
            r.flow_points = fr.points;
            r.flow_rms_px = fr.rms_px;
            r.flow_correction_px = fr.correction_px;
        }
    }
    return r;
}

}  // namespace aeroeval
