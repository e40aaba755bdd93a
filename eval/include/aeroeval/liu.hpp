// liu.hpp — the measures of Liu et al. 2013 ("Bundled camera paths for video
// stabilization") as later papers compute them (DIFRINT's metrics.py, after
// its April 2021 fixes).
//
// Homographies: SIFT (OpenCV, all keypoints unless capped), brute-force L2
// 2-NN, Lowe's ratio 0.7, cv::findHomography RANSAC 5 px, accepted with more
// than 10 ratio-test matches. B_t maps input frame t -> output frame t; M_t
// maps output frame t-1 -> output frame t.
//
//   cropping c_t   = 1 / s_t,  s_t = sqrt(B00^2 + B01^2)   (B normalised, B22 = 1)
//   CR             = min(mean_t c_t, 1); also min_t c_t; zoom = mean_t s_t
//   distortion d_t = sigma2 / sigma1, the singular values of B's 2x2 part
//                    (not the eigenvalue ratio: eigenvalues go complex under
//                    rotation); DV = min_t d_t (the worst frame), also the mean
//   stability: P_1 = M_1, P_t = P_t-1 M_t (DIFRINT's product order); signals
//     translation |(P02, P12)|, rotation atan2(P10, P00), and per axis P02, P12;
//     E = |FFT|^2 of a signal, DC dropped, the first half of the rest kept;
//     share = (sum of the 5 lowest kept bins) / (sum of all kept bins)
//     (1 when the signal is constant). Stability score = mean of the
//     translation and rotation shares (DIFRINT's convention); per-axis x, y
//     and the min of translation/rotation are reported too.
//   Failed pairs: B_t missing -> frame skipped in CR/DV (counted); M_t
//   missing -> identity (counted).
#pragma once

#include "aeroeval/camera.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace aeroeval {

struct SiftPairOptions {
    double ratio = 0.7;
    double ransac_px = 5.0;
    int min_matches = 11;  // "more than 10"
    int max_features = 0;  // 0 = all keypoints (as DIFRINT)
};

struct SiftFeatures {
    std::vector<cv::Point2f> pts;
    cv::Mat desc;
};

// Thread-safe.
SiftFeatures siftFeatures(const cv::Mat& gray8, const SiftPairOptions& opt = {});
// Homography mapping `from` -> `to`; nullopt with too few matches or no model.
std::optional<Mat3> siftHomography(const SiftFeatures& from, const SiftFeatures& to, const SiftPairOptions& opt = {});

double croppingOf(const Mat3& B);
double distortionOf(const Mat3& B);

struct LiuCropDistortion {
    int frames = 0, failed = 0;
    double cropping = 0, cropping_min = 0;
    double distortion = 0, distortion_mean = 0;
    double zoom = 0;  // mean_t s_t (= 1 / c_t): the output's scale relative to the input, not clamped
};
LiuCropDistortion cropAndDistortion(const std::vector<std::optional<Mat3>>& B);

// Share of the 5 lowest non-DC bins in the kept half of |FFT|^2.
double lowFrequencyShare(const std::vector<double>& signal, int bins = 5);

struct StabilityScore {
    int pairs = 0, failed = 0;
    double score = 0;  // (translation + rotation) / 2
    double translation = 0, rotation = 0, x = 0, y = 0;
    double min_tr = 0;  // min(translation, rotation)
};
// M[t] for t = 1..N-1 maps frame t-1 -> t (M[0] is ignored).
StabilityScore stabilityScore(const std::vector<std::optional<Mat3>>& M);

}  // namespace aeroeval
