// The frame fingerprint (plugin/src/frame_fingerprint): the 8-bit luma path
// sums its blocks with cv::sum; it must give exactly the means of the
// per-pixel path that 16-bit planes take (and that older logs were written
// with), at any frame size, blocks of unequal width included.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "frame_fingerprint.hpp"

using aerostab::plugin::fingerprint_luma;

TEST(FrameFingerprint, BlockSumsGiveThePerPixelMeans) {
    cv::RNG rng(7);
    for (const cv::Size size : {cv::Size(1920, 1080), cv::Size(1280, 720), cv::Size(641, 359), cv::Size(13, 7),
                                cv::Size(5, 3), cv::Size(1, 1)}) {
        cv::Mat y(size, CV_8U);
        rng.fill(y, cv::RNG::UNIFORM, 0, 256);
        cv::Mat deep;
        y.convertTo(deep, CV_16U);  // bits = 8: the per-pixel path, shifted by nothing
        const auto fast = fingerprint_luma(y, 8), slow = fingerprint_luma(deep, 8);
        ASSERT_EQ(fast.size(), 48u);
        EXPECT_EQ(fast, slow) << size;
    }
    // A picture whose blocks differ: the means land in the right blocks.
    cv::Mat ramp(60, 80, CV_8U);
    for (int r = 0; r < ramp.rows; ++r)
        for (int c = 0; c < ramp.cols; ++c) ramp.at<uint8_t>(r, c) = static_cast<uint8_t>(c / 10 * 30 + r / 10);
    const auto f = fingerprint_luma(ramp, 8);
    // 10x10 blocks: block (row R, column C) is 30 C + R throughout.
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 8; ++c) EXPECT_EQ(f[static_cast<size_t>(r * 8 + c)], 30 * c + r) << r << "," << c;
}
