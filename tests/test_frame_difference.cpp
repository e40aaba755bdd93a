#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aerostab/box_geometry.hpp"
#include "aerostab/frame_difference.hpp"
#include "aerostab/moving_objects.hpp"

using namespace aerostab;

namespace {

// Smoothed noise: ground texture with detail at a few pixels.
cv::Mat texture(cv::Size size, int seed) {
    cv::Mat t(size, CV_32F);
    cv::RNG rng(seed);
    rng.fill(t, cv::RNG::NORMAL, 128, 40);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 1.2);
    return t;
}

// Frame k: the ground shifted by drift * k (a registration that is off by
// that much per frame, as over an orbit), with a 6 x 4 px car on it that
// drives at 0.5 px/frame.
cv::Mat frame(const cv::Mat& ground, int k, cv::Point2d drift, cv::Rect2d& car) {
    const cv::Matx23d shift(1, 0, drift.x * k, 0, 1, drift.y * k);
    cv::Mat f;
    cv::warpAffine(ground, f, shift, ground.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    car = cv::Rect2d(30.0 + 0.5 * k, 40.0, 6, 4);
    const cv::Rect c(static_cast<int>(std::lround(car.x)), static_cast<int>(car.y), 6, 4);
    f(c).setTo(105);
    f(cv::Rect(c.x + 1, c.y + 1, 2, 2)).setTo(175);  // a windscreen
    car.x = c.x;
    cv::Mat g;
    f.convertTo(g, CV_8U);
    return g;
}

// diff_box of the car from its keypoints' seed (its middle) after 31 frames,
// at a lag of 15 either way; depth: with the ring around it registered first.
bool car_box(cv::Point2d drift, bool depth, cv::Rect2d& box, cv::Rect2d& car) {
    MovingObjectParams p;
    p.diff_max_lag = p.parallax_diff_lag;
    const cv::Mat ground = texture({120, 90}, 7);
    FrameHistory h(ground.size());
    for (int k = 0; k <= 2 * p.diff_max_lag; ++k) h.push(frame(ground, k, drift, car), cv::Matx33d::eye(), true, p.diff_max_lag);
    const cv::Rect2d seed(car.x + 2, car.y + 1, 3, 2);
    double strength = 0.0;
    return h.diff_box(p, seed, 0.5, {}, depth, box, strength);
}

}  // namespace

// With the ground registered, the frame difference gives the car's box.
// Where the registration is off (0.12 px a frame, 1.8 and 3.7 px at the two
// lags), the ground's texture differs all around the car, and the box takes in
// the ground beside it; registering the ring around the car first (a shift of
// up to 3 px) brings the box back.
TEST(FrameDifference, AligningTheRingAroundAnObjectRecoversItsBox) {
    cv::Rect2d box, car;
    ASSERT_TRUE(car_box({0, 0}, false, box, car));
    const double registered = box_iou(box, car);
    const bool off_found = car_box({0.1, 0.07}, false, box, car);
    const double off = off_found ? box_iou(box, car) : 0.0;
    ASSERT_TRUE(car_box({0.1, 0.07}, true, box, car));
    const double aligned = box_iou(box, car);
    std::printf("[ figures  ] car box IoU: registered %.2f; registration off by 0.12 px/frame: %.2f (%s), aligned %.2f\n",
                registered, off, off_found ? "found" : "not found", aligned);
    // Measured: 1.00, 0.33, 0.83.
    EXPECT_GE(registered, 0.7);
    EXPECT_LT(off, 0.5);
    EXPECT_GE(aligned, 0.7);
}

namespace {

// 17 frames of a ground that drifts against the registration by `drift` px a
// frame (as over an orbit), with a 12 x 12 px patch of its own texture on it
// that moves `step` px a frame on top of that; the patch's verdict at the end
// for an epipole straight above it (its epipolar line is vertical).
PatchMotion patch_verdict(cv::Point2d step, cv::Point2d drift, bool textured = true) {
    MovingObjectParams p;
    const cv::Mat ground = textured ? texture({160, 120}, 3) : cv::Mat(120, 160, CV_32F, cv::Scalar(128));
    const cv::Mat roof = textured ? texture({12, 12}, 11) : cv::Mat(12, 12, CV_32F, cv::Scalar(128));
    FrameHistory h(ground.size());
    cv::Rect box;
    for (int k = 0; k <= 16; ++k) {
        cv::Mat f;
        cv::warpAffine(ground, f, cv::Matx23d(1, 0, drift.x * k, 0, 1, drift.y * k), ground.size(), cv::INTER_LINEAR,
                       cv::BORDER_REFLECT);
        box = cv::Rect(static_cast<int>(std::lround(74 + (step.x + drift.x) * k)),
                       static_cast<int>(std::lround(52 + (step.y + drift.y) * k)), 12, 12);
        roof.copyTo(f(box));
        cv::Mat g;
        f.convertTo(g, CV_8U);
        h.push(g, cv::Matx33d::eye(), true, p.diff_max_lag);
    }
    EpipoleFit fit;
    fit.ok = true;
    fit.e = cv::Vec3d(80, -400, 1);
    return h.patch_motion(p, fit, 0, box, std::hypot(step.x, step.y));
}

const char* name(PatchMotion m) {
    return m == PatchMotion::parallax ? "parallax" : m == PatchMotion::motion ? "motion" : "unknown";
}

}  // namespace

// The patch test of the track search with depth: a roof moves against the
// ground along its epipolar line (towards or away from the epipole), a car
// may move any way. A patch that moved 1 px a frame along the line is
// parallax, across it motion, also when the whole ground drifts against the
// registration by 0.5 px a frame (the displacement is taken against the
// surroundings'); a patch with no texture gives no verdict.
TEST(FrameDifference, PatchMovingAlongItsEpipolarLineIsParallaxAcrossItMotion) {
    const cv::Point2d still(0, 0), drift(0.5, 0);
    const PatchMotion along = patch_verdict({0, -1}, still), across = patch_verdict({1, 0}, still);
    const PatchMotion along_drift = patch_verdict({0, 1}, drift), across_drift = patch_verdict({-1, 0}, drift);
    const PatchMotion plain = patch_verdict({1, 0}, still, false);
    std::printf("[ figures  ] along %s, across %s; ground drifting: along %s, across %s; no texture: %s\n", name(along),
                name(across), name(along_drift), name(across_drift), name(plain));
    EXPECT_EQ(along, PatchMotion::parallax);
    EXPECT_EQ(across, PatchMotion::motion);
    EXPECT_EQ(along_drift, PatchMotion::parallax);
    EXPECT_EQ(across_drift, PatchMotion::motion);
    EXPECT_EQ(plain, PatchMotion::unknown);
}
