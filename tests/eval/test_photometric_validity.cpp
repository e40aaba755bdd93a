// Photometric validity (photometric_validity.hpp): a frame rendered from the
// still with sensor noise is valid; a black border, a border smeared by
// replicating the edge and a ghost pasted into the picture are not.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aeroeval/photometric_validity.hpp"

using namespace aeroeval;

namespace {

cv::Mat scene() {
    cv::Mat still = cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg", cv::IMREAD_COLOR);
    cv::Mat s;
    cv::resize(still(cv::Rect(0, 0, std::min(still.cols, 960), std::min(still.rows, 720))), s, cv::Size(320, 240), 0, 0,
               cv::INTER_AREA);
    return s;
}

double share(const cv::Mat& m) { return double(cv::countNonZero(m)) / double(m.total()); }

}  // namespace

TEST(PhotometricValidity, NoiseIsValidBordersSmearsAndGhostsAreNot) {
    const cv::Mat truth = scene();
    ASSERT_FALSE(truth.empty());
    cv::Mat noisy(truth.size(), CV_16SC3);
    cv::randn(noisy, cv::Scalar::all(0), cv::Scalar::all(1.5));
    cv::Mat frame;
    truth.convertTo(frame, CV_16SC3);
    frame += noisy;
    frame.convertTo(frame, CV_8UC3);
    EXPECT_GT(share(photometricValidMask(frame, truth)), 0.995);

    cv::Mat black = frame.clone();
    black(cv::Rect(0, 0, 320, 12)).setTo(cv::Scalar::all(0));
    const cv::Mat vb = photometricValidMask(black, truth);
    EXPECT_LT(share(vb(cv::Rect(0, 0, 320, 10))), 0.05);

    // The top 12 rows replicated from row 12: a smear.
    cv::Mat smear = frame.clone();
    for (int y = 0; y < 12; ++y) frame.row(12).copyTo(smear.row(y));
    EXPECT_LT(share(photometricValidMask(smear, truth)(cv::Rect(0, 0, 320, 10))), 0.6);

    // A car-sized box of another colour (a ghost) where the scene has ground.
    cv::Mat ghost = frame.clone();
    ghost(cv::Rect(100, 100, 24, 12)).setTo(cv::Scalar(255, 0, 255));
    EXPECT_LT(share(photometricValidMask(ghost, truth)(cv::Rect(102, 102, 20, 8))), 0.05);
}
