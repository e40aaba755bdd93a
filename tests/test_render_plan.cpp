#include <gtest/gtest.h>

#include <cmath>

#include "aerostab/camera_path.hpp"
#include "aerostab/render_plan.hpp"
#include "aerostab/zoom.hpp"

using namespace aerostab;

namespace {
// A log whose camera pans right 2 px/frame with a 3 px, 5 Hz shake in x and y.
AnalysisLog shaky_pan(int n, double shake) {
    AnalysisLog log;
    log.width = 640;
    log.height = 480;
    log.fps_num = 30;
    std::vector<Similarity> views(n);
    for (int k = 0; k < n; ++k)
        views[k] = Similarity{1, 0, 2.0 * k + shake * std::sin(k * 2 * M_PI / 6),
                              shake * std::cos(k * 2 * M_PI / 7)};
    for (int k = 0; k < n; ++k) {
        FrameRecord f;
        f.index = k;
        if (k == 0) {
            f.flags = kFlagFirst;
        } else {
            // motion M_k = W_k^-1 * W_{k-1}
            const Similarity m = views[k].inverse().after(views[k - 1]);
            f.scale = m.scale(); f.angle = m.angle(); f.tx = m.tx; f.ty = m.ty;
            f.matches = 100; f.inliers = 90; f.confidence = 0.9;
        }
        log.frames.push_back(f);
    }
    return log;
}
}  // namespace

TEST(RenderPlan, RemovesShakeKeepsPan) {
    const AnalysisLog log = shaky_pan(150, 3.0);
    RenderParams p;
    p.smoother = "gaussian";
    p.border = "black";
    const RenderPlan plan = plan_render(log, p);
    ASSERT_EQ(plan.corrections.size(), 150u);
    // The output view path is the intended one: x = 2k (pan kept), y constant, within a small
    // residue. Paths start at frame 0's view, so subtract its shake (x: 0, y: 3).
    for (size_t k = 20; k < 130; ++k) {
        EXPECT_NEAR(plan.intended[k].tx, 2.0 * k, 0.3) << k;
        EXPECT_NEAR(plan.intended[k].ty, -3.0, 0.3) << k;
    }
    EXPECT_DOUBLE_EQ(plan.zoom, 1.0);
}

TEST(RenderPlan, AutoZoomHidesBordersWithinBudget) {
    const AnalysisLog log = shaky_pan(150, 3.0);
    RenderParams p;  // crop, automatic zoom, max 1.1
    const RenderPlan plan = plan_render(log, p);
    EXPECT_GT(plan.zoom, 1.0);
    EXPECT_LE(plan.zoom, 1.1);
    for (const auto& c : plan.corrections) EXPECT_LE(required_zoom(c, 640, 480), 1.0 + 1e-9);  // no border anywhere
}

TEST(RenderPlan, CorrectionsAreLimitedToTheZoomBudget) {
    const AnalysisLog log = shaky_pan(150, 40.0);  // shake far beyond what 2% zoom can hide
    RenderParams p;
    p.max_zoom = 1.02;
    const RenderPlan plan = plan_render(log, p);
    EXPECT_LE(plan.zoom, 1.02 + 1e-12);
    EXPECT_GT(plan.limited_frames, 0);
    for (const auto& c : plan.corrections) EXPECT_LE(required_zoom(c, 640, 480), 1.0 + 1e-6);
}

TEST(RenderPlan, RejectsBadParameters) {
    const AnalysisLog log = shaky_pan(10, 1.0);
    RenderParams p;
    p.smoother = "nope";
    EXPECT_THROW(plan_render(log, p), std::invalid_argument);
    p = RenderParams{};
    p.zoom = 0.5;
    EXPECT_THROW(plan_render(log, p), std::invalid_argument);
    p = RenderParams{};
    p.lock = "maybe";
    EXPECT_THROW(plan_render(log, p), std::invalid_argument);
    p = RenderParams{};
    p.smoothness = 101;
    EXPECT_THROW(plan_render(log, p), std::invalid_argument);
}
