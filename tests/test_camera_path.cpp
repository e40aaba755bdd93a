// The camera path of pass 2: the L1-optimal path inside the crop (l1_path),
// the automatic crop budget, the lock and the smoothness knob (render_plan),
// the crop room (zoom), the path CSV (plugin/src/path_csv). Paths are made
// with known shake, so every figure has a ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "aerostab/camera_path.hpp"
#include "aerostab/l1_path.hpp"
#include "aerostab/render_plan.hpp"
#include "aerostab/shake_refinement.hpp"
#include "aerostab/smoother.hpp"
#include "aerostab/zoom.hpp"
#include "path_csv.hpp"

using namespace aerostab;

namespace {

constexpr int kW = 640, kH = 480;

// Views W_k of a camera panning (px/frame) with shake: sums of sinusoids in
// x and y (px) and in rotation (radians), none slower than 0.5 Hz at 30 fps.
std::vector<Similarity> shaky_views(int n, double pan, double shake, double rot_shake) {
    std::vector<Similarity> v(n);
    for (int k = 0; k < n; ++k) {
        const double x = pan * k + shake * (0.6 * std::sin(k * 2 * M_PI / 9) + 0.4 * std::sin(k * 2 * M_PI / 47 + 1));
        const double y = shake * (0.7 * std::cos(k * 2 * M_PI / 13) + 0.3 * std::sin(k * 2 * M_PI / 31));
        const double a = rot_shake * std::sin(k * 2 * M_PI / 17 + 0.5);
        v[k] = Similarity::from_params(1.0, a, x, y);
    }
    return v;
}

AnalysisLog log_of(const std::vector<Similarity>& views) {
    AnalysisLog log;
    log.width = kW;
    log.height = kH;
    log.fps_num = 30;
    for (size_t k = 0; k < views.size(); ++k) {
        FrameRecord f;
        f.index = static_cast<int64_t>(k);
        if (k == 0) {
            f.flags = kFlagFirst;
        } else {
            const Similarity m = views[k].inverse().after(views[k - 1]);  // M_k = W_k^-1 W_{k-1}
            f.scale = m.scale(), f.angle = m.angle(), f.tx = m.tx, f.ty = m.ty;
            f.matches = 100, f.inliers = 90, f.confidence = 0.9;
        }
        log.frames.push_back(f);
    }
    return log;
}

// The residual shake of an output whose view path is `p`: the RMS distance
// of its centre from its own 31-frame moving average (aeroeval shake's box
// measure), over the frames whose window fits.
double residual_shake(const std::vector<Similarity>& p) {
    const PathSignals s = to_signals(p);
    const int n = static_cast<int>(p.size()), h = 15;
    double sum = 0;
    int count = 0;
    for (int k = h; k + h < n; ++k) {
        double mx = 0, my = 0;
        for (int j = -h; j <= h; ++j) mx += s.x[k + j], my += s.y[k + j];
        mx /= 2 * h + 1, my /= 2 * h + 1;
        sum += (s.x[k] - mx) * (s.x[k] - mx) + (s.y[k] - my) * (s.y[k] - my);
        ++count;
    }
    return std::sqrt(sum / count);
}

double worst_zoom(const std::vector<Similarity>& views, const std::vector<Similarity>& intended) {
    double z = 1.0;
    for (const auto& c : corrections(views, intended)) z = std::max(z, required_zoom(c, kW, kH));
    return z;
}

}  // namespace

TEST(L1Path, HoldsAHoverStillWhenTheCropAllows) {
    // 3 px of shake and 0.2 degrees of rotation, a 5% crop: room enough to hold the view.
    const auto views = shaky_views(200, 0.0, 3.0, 0.2 * M_PI / 180);
    L1PathStats st;
    const auto path = l1_smooth_path(views, {0}, kW, kH, 1.05, L1PathParams{}, {}, &st);
    EXPECT_EQ(st.failed, 0);
    const PathSignals s = to_signals(path);
    double worst = 0;
    for (size_t k = 1; k < path.size(); ++k)
        worst = std::max({worst, std::abs(s.x[k] - s.x[0]), std::abs(s.y[k] - s.y[0]),
                          std::abs(s.angle[k] - s.angle[0]) * 400});
    std::printf("[ figures  ] hover, 5%% crop: the path moves %.4f px at most; %d LPs, %.1f ms\n", worst, st.solves,
                st.seconds * 1e3);
    EXPECT_LT(worst, 0.05);
    EXPECT_LE(worst_zoom(views, path), 1.05 + 1e-6);
}

TEST(L1Path, KeepsAPanAtItsRateAndStaysInsideTheCrop) {
    const auto views = shaky_views(300, 2.0, 4.0, 0.3 * M_PI / 180);
    const auto path = l1_smooth_path(views, {0}, kW, kH, 1.03, L1PathParams{});
    const PathSignals s = to_signals(path);
    // The crop holds everywhere (the LP is linearized in the rotation; the
    // margin covers it), and the path runs at the pan's rate.
    EXPECT_LE(worst_zoom(views, path), 1.03 + 1e-6);
    const double rate = (s.x[250] - s.x[50]) / 200.0;
    EXPECT_NEAR(rate, 2.0, 0.05);
    EXPECT_LT(residual_shake(path), 0.25 * residual_shake(views));
}

TEST(L1Path, WindowsJoinWithoutAJump) {
    // Windows of 150 frames (100 kept) against one LP over the whole clip.
    const auto views = shaky_views(330, 1.0, 4.0, 0.2 * M_PI / 180);
    L1PathParams one;
    one.window = 1000;
    one.keep = 997;
    L1PathStats st;
    const auto windowed = l1_smooth_path(views, {0}, kW, kH, 1.03, L1PathParams{}, {}, &st);
    const auto whole = l1_smooth_path(views, {0}, kW, kH, 1.03, one);
    EXPECT_EQ(st.solves, 3);
    const PathSignals a = to_signals(windowed), b = to_signals(whole);
    double jerk = 0;  // largest change of velocity, px/frame^2
    for (size_t k = 1; k + 1 < a.x.size(); ++k)
        jerk = std::max({jerk, std::abs(a.x[k + 1] - 2 * a.x[k] + a.x[k - 1]),
                         std::abs(a.y[k + 1] - 2 * a.y[k] + a.y[k - 1])});
    const double sa = residual_shake(windowed), sb = residual_shake(whole);
    std::printf("[ figures  ] windowed %.3f px, one LP %.3f px residual shake; largest velocity change %.3f px/frame\n",
                sa, sb, jerk);
    EXPECT_LT(sa, sb * 1.15 + 0.02);
    EXPECT_LT(jerk, 1.0);
    EXPECT_LE(worst_zoom(views, windowed), 1.03 + 1e-6);
}

// render_plan solves a path again with a smaller crop (the mean view zoom);
// that solve starts from the first one's LP bases and must land on a path as
// good as a cold solve's.
TEST(L1Path, WarmStartGivesTheColdPath) {
    const auto views = shaky_views(330, 1.0, 4.0, 0.2 * M_PI / 180);
    L1WarmStart warm;
    L1PathStats first, again;
    l1_smooth_path(views, {0}, kW, kH, 1.03, L1PathParams{}, {}, &first, {}, &warm);
    ASSERT_EQ(warm.bases.size(), static_cast<size_t>(first.solves));
    for (const auto& b : warm.bases) EXPECT_FALSE(b.empty());
    const auto warmed = l1_smooth_path(views, {0}, kW, kH, 1.025, L1PathParams{}, {}, &again, {}, &warm);
    const auto cold = l1_smooth_path(views, {0}, kW, kH, 1.025, L1PathParams{});
    EXPECT_EQ(again.failed, 0);
    const PathSignals a = to_signals(warmed), b = to_signals(cold);
    double diff = 0.0;
    for (size_t k = 0; k < a.x.size(); ++k) diff = std::max({diff, std::abs(a.x[k] - b.x[k]), std::abs(a.y[k] - b.y[k])});
    std::printf("[ figures  ] warm start: largest difference from the cold path %.5f px; %.1f against %.1f ms\n", diff,
                again.seconds * 1e3, first.seconds * 1e3);
    // The L1 LP is degenerate (optima tie), so the vertex may differ a little.
    EXPECT_LT(diff, 0.1);
    EXPECT_NEAR(residual_shake(warmed), residual_shake(cold), 0.02 * residual_shake(cold) + 0.005);
    EXPECT_LE(worst_zoom(views, warmed), 1.025 + 1e-6);
}

TEST(L1Path, CorrectionLimitsBoundTheDeviation) {
    const auto views = shaky_views(150, 0.0, 6.0, 0.0);
    L1PathParams p;
    p.max_correction[0] = p.max_correction[1] = 1.5;
    const auto path = l1_smooth_path(views, {0}, kW, kH, 1.05, p);
    for (size_t k = 0; k < path.size(); ++k) {
        EXPECT_LE(std::abs(path[k].tx - views[k].tx), 1.5 + 1e-6) << k;
        EXPECT_LE(std::abs(path[k].ty - views[k].ty), 1.5 + 1e-6) << k;
    }
}

// The zoom a viewer sees is the mean scale of the output's corrections (the
// crop times what the path zooms in on top of it); aeroeval compare measures
// vid.stab's zoom so. The automatic zoom and -p zoom= are that mean, for the
// l1 path (which zooms in to buy room) and the Gaussian alike, with no border
// shown anywhere. A fixed zoom of 1.01 is below what the shake needs, so both
// smoothers must be limited to it.
static double mean_view_zoom(const RenderPlan& plan) {
    double sum = 0.0;
    for (const auto& c : plan.corrections) sum += std::log(c.scale());
    return std::exp(sum / static_cast<double>(plan.corrections.size()));
}

TEST(PathPlan, MeanViewZoomIsTheZoomAskedFor) {
    auto views = shaky_views(300, 1.0, 4.0, 0.2 * M_PI / 180);
    for (size_t k = 0; k < views.size(); ++k)  // and 1% of zoom shake
        views[k] = Similarity::from_params(1.0 + 0.01 * std::sin(k * 2 * M_PI / 11), views[k].angle(), views[k].tx,
                                           views[k].ty);
    const AnalysisLog log = log_of(views);
    for (const char* smoother : {"l1", "gaussian"}) {
        RenderParams p;
        p.smoother = smoother;
        const RenderPlan a = plan_render(log, p);
        const double mean = mean_view_zoom(a);
        std::printf("[ figures  ] %s: budget %.4f, crop %.4f, mean view zoom %.4f, residual shake %.3f px\n", smoother,
                    a.zoom_budget, a.zoom, mean, residual_shake(a.intended));
        EXPECT_GT(a.zoom_budget, 1.01) << smoother;
        EXPECT_LE(mean, a.zoom_budget * (1.0 + 3e-4)) << smoother;
        EXPECT_LT(a.zoom, a.zoom_budget) << smoother << ": the crop gave up what the path zooms in";
        for (const auto& c : a.corrections) EXPECT_LE(required_zoom(c, kW, kH), 1.0 + 1e-6) << smoother;
    }
    // A zoom given with -p zoom=: the same mean, inside the crop (the
    // Gaussian at a fixed zoom was not limited to it before).
    for (const char* smoother : {"l1", "gaussian"}) {
        RenderParams fixed;
        fixed.smoother = smoother;
        fixed.zoom = 1.01;
        const RenderPlan b = plan_render(log, fixed);
        EXPECT_LE(mean_view_zoom(b), 1.01 * (1.0 + 3e-4)) << smoother;
        EXPECT_GE(mean_view_zoom(b), 1.01 * (1.0 - 1.1e-3)) << smoother;
        EXPECT_LE(b.zoom, 1.01) << smoother;
        for (const auto& c : b.corrections) EXPECT_LE(required_zoom(c, kW, kH), 1.0 + 1e-6) << smoother;
    }
}

TEST(PathPlan, AutomaticZoomIsVidstabsRuleOnTheMotion) {
    // Shake only in y, fast enough (period 4 frames) that the reference
    // Gaussian removes all of it: the corrections are the shake, +-3 px, and
    // vid.stab's rule zooms 1 + 2 * 3 / 480.
    std::vector<Similarity> v(300);
    for (int k = 0; k < 300; ++k) v[k] = Similarity::from_params(1, 0, 0, 3.0 * std::sin(k * M_PI / 2 + M_PI / 4));
    RenderParams p;
    const RenderPlan plan = plan_render(log_of(v), p);
    EXPECT_NEAR(plan.zoom_budget, 1.0 + 2.0 * 3.0 * std::sqrt(0.5) / 480.0, 1.5e-3);
    // smoothness 100 doubles the margin, 0 leaves the camera as it was.
    p.smoothness = 100;
    EXPECT_NEAR(plan_render(log_of(v), p).zoom_budget - 1.0, 2.0 * (plan.zoom_budget - 1.0), 1e-9);
    p.smoothness = 0;
    const RenderPlan none = plan_render(log_of(v), p);
    EXPECT_DOUBLE_EQ(none.zoom, 1.0);
    EXPECT_LT(residual_shake(none.intended), residual_shake(none.views) * 1.01 + 1e-3);
}

TEST(PathPlan, LockHoldsAHoverButNotASlowPan) {
    RenderParams p;  // lock=auto
    const RenderPlan hover = plan_render(log_of(shaky_views(240, 0.0, 2.0, 0.0)), p);
    EXPECT_EQ(hover.held_frames, 240);
    const RenderPlan slow = plan_render(log_of(shaky_views(240, 0.2, 2.0, 0.0)), p);
    EXPECT_EQ(slow.held_frames, 0);
    const PathSignals s = to_signals(slow.intended);
    EXPECT_NEAR((s.x[200] - s.x[40]) / 160.0, 0.2, 0.03) << "the slow pan is followed";
    p.lock = "off";
    EXPECT_EQ(plan_render(log_of(shaky_views(240, 0.0, 2.0, 0.0)), p).held_frames, 0);
}

// A hover whose shake has a few peaks beyond the crop the automatic zoom
// allows (it hides 98% of the corrections): the held view stays still through
// them, its window passing the frame's edge by at most 0.5% of the half-size
// (a sliver the render replicates), where a strict crop must follow them.
TEST(PathPlan, HeldHoverOverscansTheCropForItsPeaks) {
    auto views = shaky_views(150, 0.0, 2.0, 0.0);
    for (int k = 70; k < 76; ++k) views[k] = Similarity::from_params(1.0, 0.0, views[k].tx + 3.0, views[k].ty - 2.5);
    RenderParams p;  // lock=auto, border=crop
    const RenderPlan held = plan_render(log_of(views), p);
    ASSERT_EQ(held.held_frames, 150);
    const double reach = worst_zoom(held.views, held.intended);
    p.lock = "off";
    const RenderPlan free = plan_render(log_of(views), p);
    std::printf("[ figures  ] hover with peaks, zoom %.4f: held %.3f px (window needs %.4f), lock off %.3f px (%.4f)\n",
                held.zoom, residual_shake(held.intended), reach, residual_shake(free.intended),
                worst_zoom(free.views, free.intended));
    EXPECT_GT(reach, held.zoom * 1.001) << "the held view uses the overscan";
    EXPECT_LE(reach, held.zoom * 1.005 + 1e-4) << "by at most 0.5%";
    EXPECT_LE(worst_zoom(free.views, free.intended), free.zoom + 1e-4) << "an unheld path keeps the strict crop";
    EXPECT_LT(residual_shake(held.intended), 0.5 * residual_shake(free.intended));
    p.lock = "auto";
    p.border = "black";  // painted borders: no overscan
    const RenderPlan painted = plan_render(log_of(views), p);
    EXPECT_LE(worst_zoom(painted.views, painted.intended), painted.zoom_budget + 1e-4);
}

TEST(CropRoom, IsTheCropMarginOnEachAxis) {
    const Similarity id = Similarity::identity();
    const CropRoom r = crop_room(id, id, 1.02, kW, kH);
    const double hx = (kW - 1) * 0.5, hy = (kH - 1) * 0.5;
    EXPECT_NEAR(r.x.hi, hx * (1 - 1 / 1.02), 1e-3);
    EXPECT_NEAR(r.x.lo, -r.x.hi, 1e-3);
    EXPECT_NEAR(r.y.hi, hy * (1 - 1 / 1.02), 1e-3);
    EXPECT_GT(r.angle.hi, 0.0);
    EXPECT_LT(r.log_scale.lo, 0.0);  // a larger view (zoom out) runs out of room...
    EXPECT_NEAR(r.log_scale.hi, std::log(1.02), 1e-4);  // ...a smaller one only at the crop's own zoom
    EXPECT_TRUE(std::isnan(crop_room(id, Similarity::from_params(1, 0, 50, 0), 1.02, kW, kH).x.lo));
}

TEST(CropPolytope, IsTheCropForMovesOfPositionAndAngleTogether) {
    // A rotated, shifted camera and a view inside its crop: moves the rows
    // allow (kept 0.05 px inside) fit exactly, moves 0.05 px past a row do not.
    const Similarity view = Similarity::from_params(1.01, 0.4 * M_PI / 180, 3.0, -2.0);
    const Similarity intended = Similarity::from_params(1.01, 0.1 * M_PI / 180, 1.0, -1.0);
    const double zoom = 1.03, arm = std::hypot(kW - 1, kH - 1) * 0.5 / zoom;
    const CropPolytope poly = crop_polytope(view, intended, zoom, kW, kH, arm, 0.0);
    auto fits = [&](const double d[3]) {
        const Similarity v = Similarity::from_params(intended.scale(), intended.angle() + d[2] / arm,
                                                     intended.tx + d[0], intended.ty + d[1]);
        return required_zoom(v.inverse().after(view), kW, kH) <= zoom;
    };
    auto slack = [&](const double d[3]) {  // the least of b - a.d over the rows
        double least = HUGE_VAL;
        for (const auto& r : poly.rows) least = std::min(least, r.b - (r.a[0] * d[0] + r.a[1] * d[1] + r.a[2] * d[2]));
        return least;
    };
    const double zero[3] = {0, 0, 0};
    ASSERT_TRUE(fits(zero));
    EXPECT_GT(slack(zero), 0.0);
    uint32_t seed = 7;
    auto uniform = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0 * 2.0 - 1.0; };
    int inside = 0, outside = 0;
    for (int i = 0; i < 4000; ++i) {
        double d[3] = {12.0 * uniform(), 10.0 * uniform(), 8.0 * uniform()};
        const double s = slack(d);
        if (s > 0.05) {
            ++inside;
            EXPECT_TRUE(fits(d)) << d[0] << " " << d[1] << " " << d[2];
        } else if (s < -0.05) {
            ++outside;
            EXPECT_FALSE(fits(d)) << d[0] << " " << d[1] << " " << d[2];
        }
    }
    EXPECT_GT(inside, 100);
    EXPECT_GT(outside, 100);
}

TEST(PathCsv, OneRowPerFrameWithTheCropRoom) {
    const AnalysisLog log = log_of(shaky_views(60, 1.0, 2.0, 0.0));
    const RenderPlan plan = plan_render(log, RenderParams{});
    const std::string text = plugin::path_csv_text(plan, kW, kH, "l1");
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.rfind("# aerostab path v1 width=640 height=480 zoom=", 0), 0u) << line;
    int rows = 0, header = 0;
    while (std::getline(in, line)) {
        if (line[0] == '#') continue;
        if (line.rfind("frame,", 0) == 0) { ++header; continue; }
        int k;
        double x, y, a, s, xs, ys, as, ss, xlo, xhi;
        ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &k, &x, &y, &a, &s, &xs, &ys,
                              &as, &ss, &xlo, &xhi), 11) << line;
        EXPECT_EQ(k, rows);
        EXPECT_NEAR(x, plan.views[k].tx, 1e-3);
        EXPECT_LE(xlo, xs + 1e-3);
        EXPECT_GE(xhi, xs - 1e-3);
        ++rows;
    }
    EXPECT_EQ(header, 1);
    EXPECT_EQ(rows, 60);
}

// The shake refinement (shake_refinement.hpp).
TEST(ShakeRefinement, HighPassEnergyIsZeroOnAStraightPathAndCountsTheEnds) {
    std::vector<double> line(50), bump(50, 0.0);
    for (int k = 0; k < 50; ++k) line[k] = 3.0 - 0.7 * k;
    EXPECT_NEAR(high_pass_energy(line, 15), 0.0, 1e-18);
    // One frame 1 px off at the clip's start: its own window is [0, 2] there
    // (h_1 = 1), so it counts, and so does every window holding it.
    bump[1] = 1.0;
    const double e = high_pass_energy(bump, 15);
    // r_1 = 1 - 1/3; r_2 (window 0..4) = -1/5; r_k = -1/(2k+1) up to k = 15, then -1/31 while k-15 <= 1.
    double want = (2.0 / 3) * (2.0 / 3);
    for (int k = 2; k <= 16; ++k) {
        const int hk = std::min(k, 15);
        want += 1.0 / ((2.0 * hk + 1) * (2.0 * hk + 1));
    }
    EXPECT_NEAR(e, want, 1e-12);
}

TEST(ShakeRefinement, SpendsTheCropRoomOnTheShakeAndStaysInsideIt) {
    // Shake of +-4 px and 0.2 degrees; the crop at zoom 1.02 leaves +-6.3 x
    // +-4.7 px. The start: the camera's path smoothed (a Gaussian, radius 15),
    // and where that needs more than the crop, the camera's own view.
    const auto views = shaky_views(240, 1.0, 4.0, 0.2 * M_PI / 180);
    const double zoom = 1.02;
    std::vector<Similarity> start = GaussianSmoother(15).smooth_path(views, {0});
    int kept = 0;
    for (size_t k = 0; k < views.size(); ++k) {
        if (required_zoom(start[k].inverse().after(views[k]), kW, kH) > zoom) start[k] = views[k];
        else ++kept;
    }
    ASSERT_GT(kept, 200);
    std::vector<Similarity> refined = start;
    const double moved = refine_shake(views, refined, {0}, std::vector<double>(views.size(), zoom), kW, kH);
    // The objective: the centre's 1 s energy plus the picture's turn (the
    // angle as arc at the output's RMS radius, half diagonal / sqrt(3), in input px).
    const double arm = std::hypot(kW - 1, kH - 1) * 0.5 / std::sqrt(3.0) / zoom;
    auto energy = [&](const std::vector<Similarity>& path) {
        const PathSignals s = to_signals(path);
        std::vector<double> arc = s.angle;
        for (double& a : arc) a *= arm;
        return high_pass_energy(s.x, 15) + high_pass_energy(s.y, 15) + high_pass_energy(arc, 15);
    };
    auto turn = [&](const std::vector<Similarity>& path) {
        std::vector<double> arc = to_signals(path).angle;
        for (double& a : arc) a *= arm;
        return std::sqrt(high_pass_energy(arc, 15) / static_cast<double>(arc.size()));
    };
    const double before = residual_shake(start), after = residual_shake(refined);
    std::printf("[ figures  ] residual shake %.3f -> %.3f px at crop %.2f (picture's turn %.3f -> %.3f px, camera %.3f), "
                "largest move %.2f px\n",
                before, after, zoom, turn(start), turn(refined), turn(views), moved);
    EXPECT_GT(moved, 0.1);
    EXPECT_LT(after, 0.8 * before);
    EXPECT_LT(energy(refined), 0.5 * energy(start));
    // The angle may give room to the centre, but never turns more than the camera does.
    EXPECT_LT(turn(refined), turn(views));
    for (size_t k = 0; k < views.size(); ++k) {
        EXPECT_LE(required_zoom(refined[k].inverse().after(views[k]), kW, kH), zoom + 1e-6) << k;
        EXPECT_DOUBLE_EQ(refined[k].scale(), start[k].scale());  // the scale stays as planned
    }
    // Without room nothing moves.
    std::vector<Similarity> still = views;
    EXPECT_EQ(refine_shake(views, still, {0}, std::vector<double>(views.size(), 1.0), kW, kH), 0.0);
}

TEST(ShakeRefinement, HeldFramesMoveOnlyToSmoothWhatTheCropForced) {
    // A held hover: the view constant, but moved 3 px over 4 frames where
    // the crop forced it (frames 118-122). Held frames keep their place away
    // from the move and round the move itself.
    const auto views = shaky_views(240, 0.0, 2.0, 0.0);
    std::vector<Similarity> plan(views.size());
    for (size_t k = 0; k < plan.size(); ++k)
        plan[k] = Similarity::from_params(1.0, 0.0, 3.0 * std::clamp((static_cast<double>(k) - 118.0) / 4.0, 0.0, 1.0), 0.0);
    const std::vector<double> limits(views.size(), 1.02);
    for (size_t k = 0; k < plan.size(); ++k) ASSERT_LE(required_zoom(plan[k].inverse().after(views[k]), kW, kH), 1.02);
    const std::vector<uint8_t> held(views.size(), 1);
    std::vector<Similarity> refined = plan, free = plan;
    refine_shake(views, refined, {0}, limits, kW, kH, held);
    refine_shake(views, free, {0}, limits, kW, kH);
    const double before = residual_shake(plan), after = residual_shake(refined), unheld = residual_shake(free);
    // Away from the step (2 s and more), the largest move: held, and not.
    auto far_move = [&](const std::vector<Similarity>& path) {
        double m = 0.0;
        for (size_t k = 0; k < plan.size(); ++k)
            if (k < 60 || k >= 180) m = std::max(m, std::hypot(path[k].tx - plan[k].tx, path[k].ty - plan[k].ty));
        return m;
    };
    const double far = far_move(refined), far_free = far_move(free);
    std::printf("[ figures  ] held: residual shake %.3f -> %.3f px (not held %.3f); largest move 2 s from the step "
                "%.3f px (not held %.3f)\n",
                before, after, unheld, far, far_free);
    EXPECT_LT(after, 0.7 * before);
    EXPECT_LT(far, 0.05 * 3.0);  // 5% of the step
    EXPECT_LT(far, 0.2 * far_free);
    for (size_t k = 0; k < views.size(); ++k)
        EXPECT_LE(required_zoom(refined[k].inverse().after(views[k]), kW, kH), 1.02 + 1e-6) << k;
    // A held view that the crop never forced stays exactly.
    std::vector<Similarity> constant(views.size(), Similarity::identity());
    std::vector<Similarity> kept = constant;
    refine_shake(views, kept, {0}, limits, kW, kH, held);
    for (size_t k = 0; k < kept.size(); ++k) EXPECT_NEAR(std::hypot(kept[k].tx, kept[k].ty), 0.0, 1e-9) << k;
}

TEST(ShakeRefinement, ShotsAreRefinedApart) {
    // Two shots 200 px apart: a path over both would pull the cut's frames
    // towards each other; each shot is refined alone, so the cut stays.
    auto views = shaky_views(120, 1.0, 2.0, 0.0);
    for (size_t k = 60; k < views.size(); ++k)
        views[k] = Similarity::from_params(1.0, views[k].angle(), views[k].tx + 200.0, views[k].ty);
    std::vector<Similarity> refined = views;
    refine_shake(views, refined, {0, 60}, std::vector<double>(views.size(), 1.05), kW, kH);
    EXPECT_GT(refined[60].tx - refined[59].tx, 190.0);
    for (const auto& c : corrections(views, refined)) EXPECT_LE(required_zoom(c, kW, kH), 1.05 + 1e-6);
}
