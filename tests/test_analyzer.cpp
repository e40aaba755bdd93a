#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/analyzer.hpp"
#include "aerostab/frame_preparation.hpp"

using namespace aerostab;

namespace {
// A 640x480 view into the aerial still (samples/aero1.jpg), moved by a
// similarity about the frame centre.
cv::Mat view(const cv::Mat& world, const Similarity& s) {
    cv::Mat out;
    cv::warpAffine(world, out, s.to_pixel_affine(world.cols, world.rows), world.size(), cv::INTER_CUBIC,
                   cv::BORDER_REFLECT);
    return out;
}
}  // namespace

TEST(Analyzer, RecoversKnownMotionOnARealAerialImage) {
    const cv::Mat world = cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg");
    ASSERT_FALSE(world.empty()) << "samples/aero1.jpg missing";
    AnalysisParams params;
    Analyzer a(params, world.size());
    const Similarity m1 = Similarity::from_params(1.01, 0.02, 4.3, -2.7);
    const Similarity m2 = Similarity::from_params(0.995, -0.015, -3.1, 5.6);
    const FrameRecord r0 = a.analyze(view(world, Similarity::identity())).record;
    EXPECT_TRUE(r0.flags & kFlagFirst);
    const FrameRecord r1 = a.analyze(view(world, m1)).record;
    const FrameRecord r2 = a.analyze(view(world, m2.after(m1))).record;
    ASSERT_FALSE(r1.flags & kFlagFailed);
    ASSERT_FALSE(r2.flags & kFlagFailed);
    EXPECT_GT(r1.inliers, 100);
    EXPECT_LT(corner_distance(r1.motion(), m1, world.cols, world.rows), 0.3);
    EXPECT_LT(corner_distance(r2.motion(), m2, world.cols, world.rows), 0.3);
    EXPECT_GT(r1.confidence, 0.5);
}

TEST(Analyzer, TexturelessFrameIsFlaggedNotWild) {
    Analyzer a(AnalysisParams{}, cv::Size(320, 240));
    const cv::Mat grey(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
    a.analyze(grey);
    const FrameRecord r = a.analyze(grey).record;
    EXPECT_TRUE(r.flags & kFlagFailed);
    EXPECT_EQ(r.scale, 1.0);
    EXPECT_EQ(r.tx, 0.0);
    EXPECT_EQ(r.ty, 0.0);
}

TEST(Analyzer, RejectsUnknownDetectorAndWrongFrames) {
    AnalysisParams p;
    p.detector = "surf";
    EXPECT_THROW(Analyzer(p, cv::Size(64, 64)), std::invalid_argument);
    Analyzer a(AnalysisParams{}, cv::Size(64, 64));
    EXPECT_THROW(a.analyze(cv::Mat(32, 32, CV_8UC3, cv::Scalar::all(0))), std::invalid_argument);
}

// Guided matching finds the same motion with a fraction of the comparisons;
// when the last motion predicts badly (a sudden jerk), the analyser falls back
// to the full search and still recovers the motion.
TEST(Analyzer, GuidedMatchingAndItsFallback) {
    const cv::Mat world = cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg");
    ASSERT_FALSE(world.empty());
    AnalysisParams full, guided;
    full.threads = guided.threads = 1;
    guided.match_radius = 0.1;
    Analyzer a(full, world.size()), g(guided, world.size());
    // Steady motion for 3 frames, then a jerk of 60 px (far outside 0.1 x 480 = 48 px of the prediction).
    const Similarity step = Similarity::from_params(1.0, 0.004, 5.0, -3.0);
    const Similarity jerk = Similarity::from_params(1.0, 0.0, -60.0, 40.0);
    Similarity pose;
    for (int k = 0; k < 5; ++k) {
        const Similarity m = k == 4 ? jerk : step;
        if (k > 0) pose = m.after(pose);
        const cv::Mat f = view(world, pose);
        const FrameRecord ra = a.analyze(f).record, rg = g.analyze(f).record;
        if (k == 0) continue;
        ASSERT_FALSE(rg.flags & kFlagFailed) << "frame " << k;
        EXPECT_LT(corner_distance(rg.motion(), m, world.cols, world.rows), 0.3) << "frame " << k;
        EXPECT_LT(corner_distance(ra.motion(), m, world.cols, world.rows), 0.3) << "frame " << k;
        EXPECT_GT(rg.inliers, ra.inliers * 9 / 10) << "frame " << k;
    }
}

// The exclusion stage's null implementation leaves every match in the fit.
TEST(Analyzer, NullExclusionLeavesNothingOut) {
    Correspondences m;
    for (int i = 0; i < 5; ++i) {
        m.prev.emplace_back(float(i), 0.f);
        m.cur.emplace_back(float(i) + 1.f, 0.f);
        m.prev_index.push_back(i);
        m.cur_index.push_back(i);
    }
    const NullMotionExclusion none;
    EXPECT_EQ(none.fit_mask(m, 3), std::vector<uint8_t>(5, 1));
    EXPECT_EQ(none.moving(m, Features{}, cv::Matx33d::eye(), std::vector<uint8_t>(5, 1)), std::vector<uint8_t>(5, 0));
}

// Frame preparation: the analysis size keeps the aspect ratio, grey is a copy.
TEST(Analyzer, FramePreparation) {
    EXPECT_EQ(analysis_size_for({1920, 1080}, 480), cv::Size(480, 270));
    EXPECT_EQ(analysis_size_for({400, 300}, 480), cv::Size(400, 300));
    EXPECT_EQ(analysis_size_for({1920, 1080}, 0), cv::Size(1920, 1080));
    cv::Mat bgr(8, 8, CV_8UC3, cv::Scalar(10, 20, 30));
    const cv::Mat g = analysis_gray(bgr, bgr.size());
    EXPECT_EQ(g.type(), CV_8UC1);
    EXPECT_NE(g.data, bgr.data);
    EXPECT_EQ(analysis_gray(bgr, {4, 4}).size(), cv::Size(4, 4));
    EXPECT_THROW(analysis_gray(cv::Mat(8, 8, CV_8UC2), {8, 8}), std::invalid_argument);
}
