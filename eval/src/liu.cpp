#include "aeroeval/liu.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>

namespace aeroeval {

SiftFeatures siftFeatures(const cv::Mat& gray, const SiftPairOptions& opt) {
    SiftFeatures f;
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(opt.max_features);
    std::vector<cv::KeyPoint> kp;
    sift->detectAndCompute(gray, cv::noArray(), kp, f.desc);
    f.pts.reserve(kp.size());
    for (const auto& k : kp) f.pts.push_back(k.pt);
    return f;
}

std::optional<Mat3> siftHomography(const SiftFeatures& a, const SiftFeatures& b, const SiftPairOptions& opt) {
    if (a.desc.rows < 2 || b.desc.rows < 2) return std::nullopt;
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(a.desc, b.desc, knn, 2);
    std::vector<cv::Point2f> src, dst;
    for (const auto& m : knn) {
        if (m.size() < 2) continue;
        if (m[0].distance < opt.ratio * m[1].distance) {
            src.push_back(a.pts[m[0].queryIdx]);
            dst.push_back(b.pts[m[0].trainIdx]);
        }
    }
    if (int(src.size()) < opt.min_matches) return std::nullopt;
    const cv::Mat H = cv::findHomography(src, dst, cv::RANSAC, opt.ransac_px);
    if (H.empty()) return std::nullopt;
    return normalised(fromMat(H));
}

double croppingOf(const Mat3& B0) {
    const Mat3 B = normalised(B0);
    return 1.0 / std::sqrt(B(0, 0) * B(0, 0) + B(0, 1) * B(0, 1));
}

double distortionOf(const Mat3& B0) {
    const Mat3 B = normalised(B0);
    const cv::Matx22d A(B(0, 0), B(0, 1), B(1, 0), B(1, 1));
    cv::Mat w;
    cv::SVD::compute(cv::Mat(A), w, cv::SVD::NO_UV);
    const double s1 = w.at<double>(0), s2 = w.at<double>(1);
    return s1 > 0 ? s2 / s1 : 0.0;
}

LiuCropDistortion cropAndDistortion(const std::vector<std::optional<Mat3>>& B) {
    LiuCropDistortion r;
    r.frames = int(B.size());
    double cs = 0, ds = 0, zs = 0;
    int n = 0;
    r.cropping_min = r.distortion = 1e300;
    for (const auto& b : B) {
        if (!b) {
            ++r.failed;
            continue;
        }
        const double c = croppingOf(*b), d = distortionOf(*b);
        cs += c;
        zs += 1.0 / c;
        ds += d;
        r.cropping_min = std::min(r.cropping_min, c);
        r.distortion = std::min(r.distortion, d);
        ++n;
    }
    if (n == 0) {
        r.cropping = r.cropping_min = r.distortion = r.distortion_mean = r.zoom = std::nan("");
        return r;
    }
    r.cropping = std::min(cs / n, 1.0);
    r.zoom = zs / n;
    r.distortion_mean = ds / n;
    return r;
}

double lowFrequencyShare(const std::vector<double>& s, int bins) {
    const int n = int(s.size());
    if (n < 3) return std::nan("");
    cv::Mat in(1, n, CV_64F), out;
    for (int i = 0; i < n; ++i) in.at<double>(i) = s[i];
    cv::dft(in, out, cv::DFT_COMPLEX_OUTPUT);
    // Bins 1..n-1 (DC dropped), first half of those: (n-1)/2 bins.
    const int kept = (n - 1) / 2;
    double low = 0, all = 0;
    for (int k = 1; k <= kept; ++k) {
        const cv::Vec2d c = out.at<cv::Vec2d>(k);
        const double e = c[0] * c[0] + c[1] * c[1];
        all += e;
        if (k <= bins) low += e;
    }
    // A constant signal (no motion at all) is perfectly stable. The scale
    // guard treats round-off of a constant as constant.
    double mag = 0;
    for (double v : s) mag = std::max(mag, std::abs(v));
    if (all <= 1e-24 * std::max(1.0, mag * mag) * n * n) return 1.0;
    return low / all;
}

StabilityScore stabilityScore(const std::vector<std::optional<Mat3>>& M) {
    StabilityScore r;
    std::vector<double> tr, rot, xs, ys;
    Mat3 P = Mat3::eye();
    for (size_t t = 1; t < M.size(); ++t) {
        ++r.pairs;
        Mat3 m = Mat3::eye();
        if (M[t])
            m = normalised(*M[t]);
        else
            ++r.failed;
        P = normalised(P * m);
        xs.push_back(P(0, 2));
        ys.push_back(P(1, 2));
        tr.push_back(std::hypot(P(0, 2), P(1, 2)));
        rot.push_back(std::atan2(P(1, 0), P(0, 0)));
    }
    r.translation = lowFrequencyShare(tr);
    r.rotation = lowFrequencyShare(rot);
    r.x = lowFrequencyShare(xs);
    r.y = lowFrequencyShare(ys);
    r.score = 0.5 * (r.translation + r.rotation);
    r.min_tr = std::min(r.translation, r.rotation);
    return r;
}

}  // namespace aeroeval
