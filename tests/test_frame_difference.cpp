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
