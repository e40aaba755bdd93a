// Damaged and awkward content in pass 1 and pass 2: scene cuts, frames with
// no texture, motion too large to be shake, frozen frames. Each case runs the
// real analyser on views cut from the aerial stills and checks the log flags
// and the path pass 2 plans from it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/analyzer.hpp"
#include "aerostab/camera_path.hpp"
#include "aerostab/render_plan.hpp"

using namespace aerostab;

namespace {

constexpr int kW = 320, kH = 240;

cv::Mat world_aero() { return cv::imread(AEROSTAB_SAMPLES_DIR "/aero1.jpg"); }
cv::Mat world_songdo() {
    cv::Mat m = cv::imread(AEROSTAB_SAMPLES_DIR "/songdo_00003_1080p.jpg"), s;
    if (m.empty()) return m;
    cv::resize(m, s, cv::Size(960, 540), 0, 0, cv::INTER_AREA);
    return s;
}

// The kW x kH window whose top-left corner is at (x, y) of the world, at
// sub-pixel positions (a pure translation of the camera).
cv::Mat window(const cv::Mat& world, double x, double y) {
    const cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, -x, 0, 1, -y);
    cv::Mat out;
    cv::warpAffine(world, out, a, cv::Size(kW, kH), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
}

// Deterministic shake of about +-2 px.
double shake(int k, double phase) { return 2.0 * std::sin(1.7 * k + phase) * std::cos(0.61 * k); }

AnalysisLog analyse(const std::vector<cv::Mat>& frames) {
    AnalysisParams p;
    p.threads = 1;
    Analyzer a(p, cv::Size(kW, kH));
    AnalysisLog log;
    log.width = kW;
    log.height = kH;
    for (const auto& f : frames) log.frames.push_back(a.analyze(f).record);
    return log;
}

std::string flags_of(const AnalysisLog& log) {
    std::string s;
    for (size_t k = 0; k < log.frames.size(); ++k)
        if (log.frames[k].flags & ~kFlagFirst) s += " " + std::to_string(k) + ":" + std::to_string(log.frames[k].flags);
    return s;
}

// Range (max - min) of the intended view centre's x over frames [a, b).
double intended_x_range(const RenderPlan& p, size_t a, size_t b) {
    double lo = 1e9, hi = -1e9;
    for (size_t k = a; k < b; ++k) {
        lo = std::min(lo, p.intended[k].tx);
        hi = std::max(hi, p.intended[k].tx);
    }
    return hi - lo;
}

}  // namespace

// A fast pan over one scene, then a hard cut to a hovering shot of another:
// the cut is flagged, and the second shot's intended path stays still rather
// than carrying on the first shot's pan (what smoothing across the cut does).
TEST(Robustness, SceneCutRestartsThePath) {
    const cv::Mat a = world_aero(), b = world_songdo();
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    std::vector<cv::Mat> frames;
    for (int k = 0; k < 30; ++k) frames.push_back(window(a, 20 + 8.0 * k + shake(k, 0), 100 + shake(k, 1)));
    for (int k = 30; k < 70; ++k) frames.push_back(window(b, 300 + shake(k, 2), 150 + shake(k, 3)));
    const AnalysisLog log = analyse(frames);
    for (size_t k = 1; k < log.frames.size(); ++k) {
        if (k == 30) EXPECT_EQ(log.frames[k].flags, uint32_t(kFlagCut)) << "flags:" << flags_of(log);
        else EXPECT_EQ(log.frames[k].flags, uint32_t(kFlagNone)) << "frame " << k << "; flags:" << flags_of(log);
    }
    RenderParams rp;
    const RenderPlan plan = plan_render(log, rp);
    // The same log with the cut taken for an ordinary failed frame: smoothed across.
    AnalysisLog joined = log;
    joined.frames[30].flags = kFlagFailed;
    const RenderPlan across = plan_render(joined, rp);
    const double still = intended_x_range(plan, 31, 70), swung = intended_x_range(across, 31, 70);
    std::printf("[ figures  ] after the cut, intended path moves %.2f px (smoothed across the cut: %.2f px)\n", still,
                swung);
    EXPECT_LT(still, 2.0);
    EXPECT_GT(swung, 5.0 * still);
    // The pan before the cut is kept (corrections small, not pinned still).
    EXPECT_GT(intended_x_range(plan, 0, 30), 150.0);
}

// A jump of more than a quarter of the frame between two frames of a steady
// pan: flagged "large", its motion interpolated from its neighbours.
TEST(Robustness, LargeMotionIsFlaggedAndInterpolated) {
    const cv::Mat a = world_aero();
    ASSERT_FALSE(a.empty());
    std::vector<cv::Mat> frames;
    for (int k = 0; k < 20; ++k) frames.push_back(window(a, 40 + 3.0 * k + (k >= 10 ? 100.0 : 0.0), 120 + 0.5 * k));
    const AnalysisLog log = analyse(frames);
    EXPECT_EQ(log.frames[10].flags, uint32_t(kFlagFailed | kFlagLarge)) << "flags:" << flags_of(log);
    for (size_t k = 1; k < log.frames.size(); ++k)
        if (k != 10) {
            EXPECT_EQ(log.frames[k].flags, uint32_t(kFlagNone)) << "frame " << k;
        }
    const auto m = usable_motions(log.frames);
    std::printf("[ figures  ] 100 px jump (0.31 of the width): flagged large, interpolated motion %.3f %.3f px\n",
                m[10].tx, m[10].ty);
    // Frame content moves by -3 px per frame in x (camera moves +3 px).
    EXPECT_NEAR(m[10].tx, -3.0, 0.3);
    EXPECT_NEAR(m[10].ty, -0.5, 0.3);
}

// Black, uniform grey and fully blurred frames inside a shaky pan: identity,
// flagged, and the path goes on through them without a jump.
TEST(Robustness, TexturelessFramesAreFlaggedWithoutAJump) {
    const cv::Mat a = world_aero();
    ASSERT_FALSE(a.empty());
    std::vector<cv::Mat> frames;
    std::vector<double> truth_x;
    for (int k = 0; k < 45; ++k) {
        const double x = 40 + 3.0 * k + shake(k, 0);
        truth_x.push_back(x);
        cv::Mat f = window(a, x, 120 + shake(k, 1));
        if (k == 10) f.setTo(cv::Scalar::all(0));
        if (k == 20) f.setTo(cv::Scalar::all(128));
        if (k == 30) cv::GaussianBlur(f, f, cv::Size(0, 0), 25.0);
        frames.push_back(f);
    }
    const AnalysisLog log = analyse(frames);
    for (int k : {10, 20, 30}) {
        const uint32_t f = log.frames[k].flags;
        EXPECT_TRUE((f & kFlagFailed) && (f & kFlagBlank)) << "frame " << k << " flags " << f;
        EXPECT_EQ(log.frames[k].tx, 0.0);
    }
    for (size_t k = 1; k < log.frames.size(); ++k) {
        EXPECT_FALSE(log.frames[k].flags & kFlagCut) << "frame " << k;
        // The frame after each blank one is matched against the one before it.
        const bool after_blank = k == 11 || k == 21 || k == 31;
        EXPECT_EQ((log.frames[k].flags & kFlagBridge) != 0, after_blank) << "frame " << k;
    }
    // The estimated camera path against the truth: the motion across each
    // blank frame is measured by the bridge, so no error accumulates.
    const auto views = accumulate_views(usable_motions(log.frames));
    double worst = 0.0, final_err = 0.0;
    for (size_t k = 0; k < views.size(); ++k) {
        if (k == 10 || k == 20 || k == 30) continue;  // a blank frame's own position is a guess, and invisible
        const double err = std::fabs(views[k].tx - (truth_x[k] - truth_x[0]));
        worst = std::max(worst, err);
        final_err = err;
    }
    std::printf("[ figures  ] path error around 3 blank frames (bridged): worst %.3f px, at the end %.3f px\n", worst,
                final_err);
    EXPECT_LT(worst, 0.5);
    const RenderPlan plan = plan_render(log, RenderParams{});
    double step = 0.0;
    for (size_t k = 1; k < plan.intended.size(); ++k)
        step = std::max(step, std::fabs((plan.intended[k].tx - plan.intended[k - 1].tx) - 3.0));
    std::printf("[ figures  ] intended path: largest deviation from the 3 px/frame pan %.2f px/frame\n", step);
    EXPECT_LT(step, 1.0);
}

// Frozen (repeated) frames are a standstill, not a failure.
TEST(Robustness, FrozenFramesAreIdentityMotion) {
    const cv::Mat a = world_aero();
    ASSERT_FALSE(a.empty());
    std::vector<cv::Mat> frames;
    for (int k = 0; k < 12; ++k) {
        const int t = k < 4 ? k : (k < 8 ? 4 : k - 3);  // frames 4..7 repeat frame 4
        frames.push_back(window(a, 60 + 3.0 * t, 120));
    }
    const AnalysisLog log = analyse(frames);
    for (size_t k = 1; k < log.frames.size(); ++k) {
        EXPECT_EQ(log.frames[k].flags, uint32_t(kFlagNone)) << "frame " << k;
        const double expect = (k >= 5 && k <= 7) ? 0.0 : -3.0;
        EXPECT_NEAR(log.frames[k].tx, expect, 0.1) << "frame " << k;
    }
}

// Pass 2's reading of the flags, on a hand-made log: a bridge is spread over
// the blank frames it spans; a failed frame is interpolated from its own shot
// only; the new flags survive the text log.
TEST(Robustness, PathReadsBridgesAndCuts) {
    AnalysisLog log;
    log.width = kW;
    log.height = kH;
    auto frame = [&](uint32_t flags, double tx) {
        FrameRecord r;
        r.index = static_cast<int64_t>(log.frames.size());
        r.flags = flags;
        r.tx = tx;
        log.frames.push_back(r);
    };
    frame(kFlagFirst, 0);
    frame(kFlagNone, -3);
    frame(kFlagFailed | kFlagBlank, 0);
    frame(kFlagFailed | kFlagBlank, 0);
    frame(kFlagBridge, -9);         // frames 2..4 together
    frame(kFlagNone, -4);
    frame(kFlagFailed, 0);          // between -4 and the cut: -4, not the next shot's +5
    frame(kFlagCut, 0);
    frame(kFlagNone, 5);
    const auto m = usable_motions(log.frames);
    const double expect[] = {0, -3, -3, -3, -3, -4, -4, 0, 5};
    for (size_t k = 0; k < m.size(); ++k) EXPECT_NEAR(m[k].tx, expect[k], 1e-9) << "frame " << k;
    EXPECT_EQ(shot_starts(log.frames), (std::vector<size_t>{0, 7}));
    const AnalysisLog back = parse_log(format_log(log));
    ASSERT_EQ(back.frames.size(), log.frames.size());
    for (size_t k = 0; k < m.size(); ++k) EXPECT_EQ(back.frames[k].flags, log.frames[k].flags) << "frame " << k;
    EXPECT_NE(format_log(log).find("failed,blank"), std::string::npos);
}
