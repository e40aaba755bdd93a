// outputMotion on exact paths: the input itself, a known drift, a pan
// followed with a constant crop, and a pan that is not followed.
#include "aeroeval/output_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace aeroeval;

const cv::Size kFrame(640, 480);

std::vector<std::optional<Mat3>> asViews(const std::vector<Mat3>& p) { return {p.begin(), p.end()}; }

std::vector<Mat3> staticPath(int n) { return std::vector<Mat3>(n, translation(-20, -10) * scaling(1.02)); }

std::vector<Mat3> panPath(int n) {
    std::vector<Mat3> p;
    for (int k = 0; k < n; ++k) p.push_back(translation(-1.5 * k, 0) * scaling(1.5));
    return p;
}

}  // namespace

TEST(OutputMotion, TheInputOfAStaticCameraDoesNotMove) {
    const std::vector<Mat3> I = staticPath(100);
    const OutputMotion m = outputMotion(asViews(I), I, kFrame);
    EXPECT_TRUE(m.static_camera);
    EXPECT_EQ(m.frames, 100);
    EXPECT_NEAR(m.drift_centre, 0, 1e-9);
    EXPECT_NEAR(m.drift_corners, 0, 1e-9);
    EXPECT_NEAR(m.figure(), 0, 1e-9);
}

TEST(OutputMotion, AKnownDriftIsReported) {
    const int n = 100;
    const std::vector<Mat3> I = staticPath(n);
    std::vector<std::optional<Mat3>> v;
    for (int k = 0; k < n; ++k) v.push_back(translation(0.1 * k, -0.05 * k) * I[k]);
    v[7].reset();  // a frame without a view is left out
    const OutputMotion m = outputMotion(v, I, kFrame);
    // |w_k| = k * hypot(0.1, 0.05); mean over the frames kept.
    double expect = 0;
    for (int k = 0; k < n; ++k)
        if (k != 7) expect += k * std::hypot(0.1, 0.05) / (n - 1);
    EXPECT_EQ(m.frames, n - 1);
    EXPECT_NEAR(m.drift_centre, expect, 0.1 * expect);
    EXPECT_NEAR(m.drift_corners, expect, 0.1 * expect);
    EXPECT_NEAR(m.drift_max, (n - 1) * std::hypot(0.1, 0.05), 1e-6);
}

TEST(OutputMotion, FollowingAPanWithAConstantCropIsNoDeviation) {
    const std::vector<Mat3> I = panPath(120);
    std::vector<std::optional<Mat3>> v;
    const Mat3 crop = translation(-16, -12) * scaling(1.05);
    for (const Mat3& H : I) v.push_back(crop * H);
    const OutputMotion m = outputMotion(v, I, kFrame);
    EXPECT_FALSE(m.static_camera);
    EXPECT_NEAR(m.deviation_centre, 0, 1e-6);
    EXPECT_NEAR(m.deviation_corners, 0, 1e-6);
}

TEST(OutputMotion, AnOutputThatStopsPanningDeviates) {
    // The output holds the view of frame 0: it deviates by 1.5 px per frame
    // from the pan; about its mean that is 1.5 * mean|k - 59.5| = 45 px.
    const std::vector<Mat3> I = panPath(120);
    const std::vector<std::optional<Mat3>> v(I.size(), I[0]);
    const OutputMotion m = outputMotion(v, I, kFrame);
    EXPECT_NEAR(m.deviation_centre, 45.0, 0.5);
    EXPECT_NEAR(m.figure(), 45.0, 0.5);
}
