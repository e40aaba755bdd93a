#include "aeroeval/output_motion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace aeroeval {
namespace {

constexpr double kStillPx = 1e-6;  // intended motion below this (px) counts as a static camera

std::array<cv::Point2d, 5> probes(cv::Size frame) {
    const auto c = frameCorners(frame);
    return {frameCentre(frame), c[0], c[1], c[2], c[3]};
}

bool intendedStatic(const std::vector<Mat3>& intended, cv::Size frame) {
    for (const Mat3& I : intended)
        if (cornerError(intended.front(), I, frame).max > kStillPx) return false;
    return true;
}

}  // namespace

OutputMotion outputMotion(const std::vector<std::optional<Mat3>>& view, const std::vector<Mat3>& intended,
                          cv::Size frame) {
    if (view.size() != intended.size()) throw std::invalid_argument("outputMotion: view and intended path differ in length");
    const auto q = probes(frame);
    // w[k][i]: probe i's displacement in frame k (frames with a view only).
    std::vector<std::array<cv::Point2d, 5>> w;
    std::optional<Mat3> Dr;
    for (size_t k = 0; k < view.size(); ++k) {
        if (!view[k]) continue;
        const Mat3 D = *view[k] * intended[k].inv();
        if (!Dr) Dr = D;
        const Mat3 M = *Dr * D.inv();
        std::array<cv::Point2d, 5> wk;
        for (int i = 0; i < 5; ++i) wk[i] = apply(M, q[i]) - q[i];
        w.push_back(wk);
    }
    if (w.empty()) throw std::invalid_argument("outputMotion: no frame has a view");
    OutputMotion m;
    m.frames = int(w.size());
    m.static_camera = intendedStatic(intended, frame);
    std::array<cv::Point2d, 5> mean{};
    for (const auto& wk : w)
        for (int i = 0; i < 5; ++i) mean[i] += wk[i] * (1.0 / m.frames);
    for (const auto& wk : w) {
        for (int i = 0; i < 5; ++i) {
            const double d = std::hypot(wk[i].x, wk[i].y), e = std::hypot(wk[i].x - mean[i].x, wk[i].y - mean[i].y);
            (i == 0 ? m.drift_centre : m.drift_corners) += d / (i == 0 ? m.frames : 4.0 * m.frames);
            (i == 0 ? m.deviation_centre : m.deviation_corners) += e / (i == 0 ? m.frames : 4.0 * m.frames);
            m.drift_max = std::max(m.drift_max, d);
        }
    }
    return m;
}

}  // namespace aeroeval
