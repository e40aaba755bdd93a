#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/analyzer.hpp"
#include "aerostab/point_tracker.hpp"

using namespace aerostab;

namespace {

cv::Mat grey_view(const cv::Mat& world, const Similarity& s) {
    cv::Mat g, out;
    cv::cvtColor(world, g, cv::COLOR_BGR2GRAY);
    cv::warpAffine(g, out, s.to_pixel_affine(g.cols, g.rows), g.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    return out;
}

cv::Mat small_world() {
    const cv::Mat w = cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg");
    cv::Mat s;
    if (!w.empty()) cv::resize(w, s, cv::Size(480, 360), 0, 0, cv::INTER_AREA);
    return s;
}

}  // namespace

// Tracked points land where the known motion puts them, survivors keep their
// order (the moving-object detector follows points by index) and the budget
// is filled with new corners.
TEST(PointTracker, FollowsAKnownMotionAndKeepsIdentities) {
    const cv::Mat world = small_world();
    ASSERT_FALSE(world.empty()) << "samples/aero1.jpg missing";
    PointTrackerParams p;
    const Similarity m = Similarity::from_params(1.004, 0.01, 3.4, -2.2);
    const TrackFrame f0 = prepare_track_frame(grey_view(world, Similarity::identity()), p);
    const TrackFrame f1 = prepare_track_frame(grey_view(world, m), p);
    const std::vector<cv::KeyPoint> pts0 = seed_points(f0, p);
    ASSERT_GT(pts0.size(), 500u);
    ASSERT_LE(static_cast<int>(pts0.size()), p.points);
    std::vector<cv::KeyPoint> pts1;
    const cv::Point2d c((world.cols - 1) * 0.5, (world.rows - 1) * 0.5);
    const Correspondences corr =
        track_points(f0, pts0, f1, p, [](const cv::Point2f& q) { return q; }, pts1);
    ASSERT_GT(corr.prev.size(), pts0.size() * 8 / 10);
    std::vector<double> err;
    for (size_t i = 0; i < corr.prev.size(); ++i) {
        const cv::Point2d want = m.apply(corr.prev[i] - c) + c;
        err.push_back(cv::norm(corr.cur[i] - want));
        EXPECT_EQ(corr.cur_index[i], static_cast<int>(i));  // survivors first, in order
        EXPECT_EQ(pts0[corr.prev_index[i]].pt.x, static_cast<float>(corr.prev[i].x));
    }
    std::sort(err.begin(), err.end());
    EXPECT_LT(err[err.size() / 2], 0.1);      // median, analysis px
    EXPECT_LT(err[err.size() * 95 / 100], 0.5);
    EXPECT_GE(pts1.size(), corr.prev.size());
    EXPECT_LE(static_cast<int>(pts1.size()), p.points + static_cast<int>(corr.prev.size()));
}

// A point whose patch changes under it (here: the second frame is another
// place altogether) does not track back to where it started, so it is
// dropped instead of reported as a large motion.
TEST(PointTracker, ForwardBackwardCheckDropsPointsOnAnotherPicture) {
    const cv::Mat world = small_world();
    ASSERT_FALSE(world.empty());
    PointTrackerParams p;
    const TrackFrame f0 = prepare_track_frame(grey_view(world, Similarity::identity()), p);
    cv::Mat other;
    cv::flip(grey_view(world, Similarity::identity()), other, -1);
    const TrackFrame f1 = prepare_track_frame(other, p);
    const std::vector<cv::KeyPoint> pts0 = seed_points(f0, p);
    std::vector<cv::KeyPoint> pts1;
    const Correspondences corr = track_points(f0, pts0, f1, p, [](const cv::Point2f& q) { return q; }, pts1);
    EXPECT_LT(corr.prev.size(), pts0.size() / 10);
}

// The analyser with tracking (the default) and with matching in every frame
// (the paper) measure the same motion; a jump too large for LK is found by
// the descriptor fallback.
TEST(PointTracker, AnalyzerTrackingAgreesWithMatchingAndFallsBackOnAJump) {
    const cv::Mat world = cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg");
    ASSERT_FALSE(world.empty());
    auto view = [&](const Similarity& s) {
        cv::Mat out;
        cv::warpAffine(world, out, s.to_pixel_affine(world.cols, world.rows), world.size(), cv::INTER_CUBIC,
                       cv::BORDER_REFLECT);
        return out;
    };
    AnalysisParams lk, match;
    match.tracking = "match";
    ASSERT_EQ(lk.tracking, "lk");
    Analyzer a(lk, world.size()), b(match, world.size());
    Similarity pose = Similarity::identity();
    const std::vector<Similarity> steps = {Similarity::from_params(1.005, 0.01, 4.3, -2.7),
                                           Similarity::from_params(0.997, -0.008, -3.1, 5.6),
                                           Similarity::from_params(1.0, 0.0, 150.0, 90.0),  // a jerk of ~175 px
                                           Similarity::from_params(1.002, 0.004, 2.0, 1.0),
                                           Similarity::from_params(0.998, -0.003, -2.5, 1.5),
                                           Similarity::from_params(1.001, 0.002, 3.0, -1.0)};
    a.analyze(view(pose));
    b.analyze(view(pose));
    for (size_t k = 0; k < steps.size(); ++k) {
        pose = steps[k].after(pose);
        const cv::Mat frame = view(pose);
        const FrameRecord ra = a.analyze(frame).record;
        const FrameRecord rb = b.analyze(frame).record;
        ASSERT_FALSE(ra.flags & kFlagFailed) << "frame " << k + 1;
        ASSERT_FALSE(rb.flags & kFlagFailed) << "frame " << k + 1;
        EXPECT_LT(corner_distance(ra.motion(), steps[k], world.cols, world.rows), 0.3) << "frame " << k + 1;
        EXPECT_LT(corner_distance(ra.motion(), rb.motion(), world.cols, world.rows), 0.3) << "frame " << k + 1;
    }
    // The jerk, and only the jerk: the frames after it are tracked again (the
    // fallback's frame hands its own corners on to the next one, and the one
    // after the jerk, which the jerk's motion mispredicts, is tracked from no
    // motion instead).
    EXPECT_EQ(a.stage_times().fallbacks, 1);
    EXPECT_EQ(a.stage_times().frames, 7);
    AnalysisParams bad;
    bad.tracking = "optical";
    EXPECT_THROW(Analyzer(bad, world.size()), std::invalid_argument);
}

// Small vehicles of an oblique view (9 x 6 analysis px, about as bright as
// the ground, driving 2 px a frame over it): points that start on a vehicle
// follow it, not the ground around it. An 11 px window, larger than the car,
// takes in the ground's stronger texture.
TEST(PointTracker, PointsOnSmallVehiclesFollowThem) {
    const cv::Mat world = small_world();
    ASSERT_FALSE(world.empty());
    cv::Mat ground;
    cv::cvtColor(world, ground, cv::COLOR_BGR2GRAY);
    const cv::Point shift(2, 0);
    std::vector<cv::Rect> cars;
    for (int y = 30; y + 6 < ground.rows - 30; y += 40)
        for (int x = 30 + (y / 40 % 2) * 20; x + 9 < ground.cols - 30; x += 50) cars.emplace_back(x, y, 9, 6);
    auto draw = [&](cv::Point off) {
        cv::Mat f = ground.clone();
        for (const cv::Rect& r : cars) {
            const cv::Rect q = r + off;
            // A car about as bright as the road, its few details weaker than
            // the ground's texture around it.
            const double m = cv::mean(ground(r + cv::Point(0, 0)))[0];
            f(q).setTo(m - 12);
            f(cv::Rect(q.x + 5, q.y + 1, 2, 4)).setTo(m + 18);  // windscreen
            f(cv::Rect(q.x + 1, q.y + 2, 2, 2)).setTo(m + 8);   // roof
        }
        return f;
    };
    auto follow_share = [&](const PointTrackerParams& p, int& on_cars) {
        const TrackFrame f0 = prepare_track_frame(draw({0, 0}), p);
        const TrackFrame f1 = prepare_track_frame(draw(shift), p);
        std::vector<cv::KeyPoint> pts1;
        const Correspondences c = track_points(f0, seed_points(f0, p), f1, p, [](const cv::Point2f& q) { return q; }, pts1);
        int follow = 0;
        on_cars = 0;
        for (size_t i = 0; i < c.prev.size(); ++i) {
            const cv::Point2d q = c.prev[i];
            bool on = false;
            for (const cv::Rect& r : cars) on |= q.x >= r.x && q.x <= r.x + r.width - 1 && q.y >= r.y && q.y <= r.y + r.height - 1;
            if (!on) continue;
            ++on_cars;
            follow += cv::norm(c.cur[i] - c.prev[i] - cv::Point2d(shift)) < 0.5;
        }
        return on_cars ? static_cast<double>(follow) / on_cars : 0.0;
    };
    PointTrackerParams p;
    int n = 0, n11 = 0;
    const double share = follow_share(p, n);
    PointTrackerParams p11 = p;
    p11.window = 11;
    const double share11 = follow_share(p11, n11);
    std::printf("[ figures  ] %zu cars: points on them following them, window %d: %.2f of %d; window 11: %.2f of %d\n",
                cars.size(), p.window, share, n, share11, n11);
    EXPECT_GE(n, static_cast<int>(cars.size()) * 3 / 4);  // corners on most cars
    EXPECT_GE(share, 0.7);  // 0.77 at 7 px (0.54 at 11)
}
