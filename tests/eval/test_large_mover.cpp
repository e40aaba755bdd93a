// The large-mover scene in memory: the object covers the stated share of the
// frame, carries most of its corners, and is drawn where its box says.
#include "aeroeval/large_mover.hpp"
#include "aeroeval/synth.hpp"

#include "eval_test_util.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

namespace {

using namespace aeroeval;

struct LargeMoverClip {
    SynthConfig cfg;
    SynthPath path;
    LargeMoverPlan plan;
    cv::Mat frame(int k) const {
        Renderer r(weakWorld(aeroeval_test::aeroStill()), minScale(path.truth));
        r.addLayer(std::make_shared<LargeMoverLayer>(plan));
        return renderFrame(r, cfg, path, k);
    }
};

LargeMoverClip makeClip() {
    LargeMoverClip c;
    c.cfg.size = cv::Size(320, 240);
    c.cfg.frames = 40;
    c.cfg.pan = {0, 0};
    c.cfg.shake_px = c.cfg.rot_shake_deg = c.cfg.zoom_shake = 0;
    c.path = planPath(c.cfg, aeroeval_test::aeroStill().size());
    c.plan = planLargeMover(aeroeval_test::aeroStill(), c.path);
    return c;
}

}  // namespace

TEST(LargeMover, CoversFortyPercentAndCarriesMostCorners) {
    const LargeMoverClip c = makeClip();
    double vis = 0;
    // Outside before 10 % of the clip, wholly inside mid-clip (frame 20 of 40: centred).
    EXPECT_TRUE(largeMoverBox(c.plan, c.path.truth[0], c.cfg.size, 0, vis).empty());
    const cv::Rect2d box = largeMoverBox(c.plan, c.path.truth[20], c.cfg.size, 20, vis);
    EXPECT_NEAR(box.area() / c.cfg.size.area(), 0.40, 0.01);
    EXPECT_NEAR(box.x + 0.5 * box.width, 0.5 * c.cfg.size.width, 1.0);
    EXPECT_DOUBLE_EQ(vis, 1.0);
    cv::Mat grey;
    cv::cvtColor(c.frame(20), grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey, corners, 400, 0.01, 4);
    int inside = 0;
    const cv::Rect2d shrunk(box.x + 2, box.y + 2, box.width - 4, box.height - 4);
    for (const auto& p : corners) inside += shrunk.contains(p);
    ASSERT_GT(corners.size(), 50u);
    EXPECT_GT(double(inside) / corners.size(), 0.7) << inside << " of " << corners.size();
}

TEST(LargeMover, CrossesTheFrameAtConstantSpeed) {
    const LargeMoverClip c = makeClip();
    double vis = 0;
    const cv::Rect2d a = largeMoverBox(c.plan, c.path.truth[16], c.cfg.size, 16, vis);
    const cv::Rect2d b = largeMoverBox(c.plan, c.path.truth[24], c.cfg.size, 24, vis);
    // (320 + 160) px over 32 frames = 15 px/frame.
    EXPECT_NEAR(c.plan.speed, 15.0, 1e-9);
    EXPECT_NEAR((b.x - a.x) / 8.0, 15.0, 0.05);
    EXPECT_TRUE(largeMoverBox(c.plan, c.path.truth[39], c.cfg.size, 39, vis).empty());
}
