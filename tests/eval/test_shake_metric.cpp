// (b) the shake metric on rendered clips (in memory, no encoding) against the
// planted truth, and (c) the frame-to-frame mode against the still mode.
#include "eval_test_util.hpp"

#include "aeroeval/shake.hpp"
#include "aeroeval/still_registration.hpp"
#include "aeroeval/synth.hpp"
#include "aeroeval/frame_motion.hpp"
#include "aeroeval/view_path.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

using namespace aeroeval;
using aeroeval_test::aeroStill;

namespace {

// One 320x240, 90-frame clip (seed 21) rendered with sensor noise along the
// true (shaken) or along the intended path, and registered to the still.
// Made lazily, once per test process (ctest runs each test in its own).
struct Clip {
    SynthConfig cfg;
    SynthPath path;
    std::vector<cv::Mat> frames;
};

Clip makeClip(bool intended_only) {
    Clip c;
    c.cfg.size = cv::Size(320, 240);
    c.cfg.frames = 90;
    c.cfg.seed = 21;
    c.path = planPath(c.cfg, aeroStill().size());
    const Renderer r(aeroStill(), minScale(intended_only ? c.path.intended : c.path.truth));
    for (int k = 0; k < c.cfg.frames; ++k) c.frames.push_back(renderFrame(r, c.cfg, c.path, k, true, intended_only));
    return c;
}

const Clip& shakenClip() {
    static const Clip c = makeClip(false);
    return c;
}

const Clip& intendedClip() {
    static const Clip c = makeClip(true);
    return c;
}

using Path = std::vector<std::optional<Mat3>>;

const Path& shakenRegistered() {
    static const Path p = stillPath(shakenClip().frames, StillRegistrar(aeroStill()));
    return p;
}

const Path& intendedRegistered() {
    static const Path p = stillPath(intendedClip().frames, StillRegistrar(aeroStill()));
    return p;
}

LowPassSpec defaultLowPass() {
    LowPassSpec lp;
    lp.window = defaultWindow(30.0);  // 31 frames
    return lp;
}

}  // namespace

// (b) Along the intended path only (no shake), the measured residual shake is
// below 0.1 px (measured: ~0.003 px) although each frame has sensor noise.
TEST(ShakeMetric, IntendedPathClipHasNoShake) {
    const Clip& c = intendedClip();
    const ShakeSummary s = residualShake(intendedRegistered(), c.cfg.size, defaultLowPass());
    EXPECT_EQ(s.failed, 0);
    EXPECT_EQ(s.scored, 60);
    EXPECT_LT(s.rms, 0.1);
    EXPECT_LT(s.corner_rms, 0.1);
    std::printf("[ figures  ] intended-only clip: residual shake %.4f px, corner RMS %.4f px\n", s.rms, s.corner_rms);
    RecordProperty("intended_shake_px", std::to_string(s.rms));
}

// (b) On the shaken clip the measurement is the planted shake's residual
// about the same low-pass (computed from the true path) within 2% (measured:
// ~0.05%); the truth is ~3 px, the planted jitter 2.5 px RMS per axis.
TEST(ShakeMetric, ShakenClipMatchesThePlantedShake) {
    const Clip& c = shakenClip();
    const LowPassSpec lp = defaultLowPass();
    const ShakeSummary s = residualShake(shakenRegistered(), c.cfg.size, lp);
    const ShakeSummary truth = residualShake(c.path.truth, c.cfg.size, lp);
    EXPECT_EQ(s.failed, 0);
    EXPECT_GT(truth.rms, 1.5);
    EXPECT_NEAR(s.rms, truth.rms, 0.02 * truth.rms);
    EXPECT_NEAR(s.rms_x, truth.rms_x, 0.02 * truth.rms_x);
    EXPECT_NEAR(s.rms_y, truth.rms_y, 0.02 * truth.rms_y);
    EXPECT_NEAR(s.corner_rms, truth.corner_rms, 0.02 * truth.corner_rms);
    std::printf("[ figures  ] shaken clip: measured %.4f px (corners %.4f), planted truth %.4f px (corners %.4f)\n",
                s.rms, s.corner_rms, truth.rms, truth.corner_rms);
    RecordProperty("shaken_shake_px", std::to_string(s.rms));
    RecordProperty("truth_shake_px", std::to_string(truth.rms));
}

// (c) The frame-to-frame mode agrees with the still mode within 5% on the
// shaken clip (measured: ~0.1%). Its accumulated drift is a slow random walk
// that the 1 s low-pass removes.
TEST(ShakeMetric, FrameToFrameAgreesWithStillMode) {
    const Clip& c = shakenClip();
    const LowPassSpec lp = defaultLowPass();
    const ShakeSummary still = residualShake(shakenRegistered(), c.cfg.size, lp);
    int failed = -1;
    const ShakeSummary f2f = residualShake(frameToFramePath(c.frames, {}, &failed), c.cfg.size, lp);
    EXPECT_EQ(failed, 0);
    EXPECT_NEAR(f2f.rms, still.rms, 0.05 * still.rms);
    EXPECT_NEAR(f2f.corner_rms, still.corner_rms, 0.05 * still.corner_rms);
    std::printf("[ figures  ] frame-to-frame %.4f px vs still %.4f px\n", f2f.rms, still.rms);
}

// The frame-to-frame mode on the shake-free clip also reads ~0 (measured ~0.002 px).
TEST(ShakeMetric, FrameToFrameOnIntendedPathClipHasNoShake) {
    const Clip& c = intendedClip();
    int failed = -1;
    const ShakeSummary s = residualShake(frameToFramePath(c.frames, {}, &failed), c.cfg.size, defaultLowPass());
    EXPECT_EQ(failed, 0);
    EXPECT_LT(s.rms, 0.1);
    std::printf("[ figures  ] frame-to-frame on the intended-only clip: %.4f px\n", s.rms);
}

// (d) An oblique view whose camera tilts and pans a little each frame, shifted
// so that the ground under the frame centre stays put: what a stabilizer that
// holds the ground still gives on an oblique view of flat ground. The tilt
// still changes the perspective, and a similarity fitted over the whole
// frame moves by the picture's mean motion, not the centre's: the similarity
// mode reads shake that is not there, `--motion homography` does not
// (measured: truth 0.000 px, corners 0.78; homography 0.014, corners 0.80;
// similarity 0.19).
TEST(ShakeMetric, FrameToFrameHomographyHoldsAnObliqueViewWhoseGroundIsStill) {
    const cv::Size size(320, 240);
    const double f = 250.0;  // px: a 65 degree horizontal field of view
    const cv::Point2d c((size.width - 1) * 0.5, (size.height - 1) * 0.5);
    const cv::Matx33d K(f, 0, c.x, 0, f, c.y, 0, 0, 1);
    const auto rot = [](double tilt, double pan) {
        const double ct = std::cos(tilt), st = std::sin(tilt), cp = std::cos(pan), sp = std::sin(pan);
        return cv::Matx33d(1, 0, 0, 0, ct, -st, 0, st, ct) * cv::Matx33d(cp, 0, sp, 0, 1, 0, -sp, 0, cp);
    };
    // The still as a nadir view of the ground, then the camera tilted 35 deg.
    const cv::Mat still = aeroStill();
    const cv::Matx33d nadir(0.8, 0, c.x - 0.4 * still.cols, 0, 0.8, c.y - 0.4 * still.rows, 0, 0, 1);
    std::vector<cv::Mat> frames;
    std::vector<Mat3> truth;
    const double deg = CV_PI / 180.0;
    std::optional<cv::Point2d> ground;  // the world point under the centre in frame 0
    for (int k = 0; k < 90; ++k) {
        const double t = k / 30.0;
        const double tilt = 35 * deg + 0.4 * deg * std::sin(2 * CV_PI * 1.7 * t) + 0.2 * deg * std::sin(2 * CV_PI * 0.9 * t + 1);
        const double pan = 0.3 * deg * std::sin(2 * CV_PI * 1.3 * t + 2);
        // Turning the camera by R maps its image by K R^-1 K^-1.
        Mat3 H = normalised(K * rot(tilt, pan).t() * K.inv() * nadir);
        if (!ground) ground = apply(H.inv(), c);
        H = normalised(translation(c.x - apply(H, *ground).x, c.y - apply(H, *ground).y) * H);
        truth.push_back(H);
        cv::Mat fr;
        cv::warpPerspective(still, fr, cv::Mat(H), size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        frames.push_back(fr);
    }
    const LowPassSpec lp = defaultLowPass();
    const ShakeSummary want = residualShake(truth, size, lp);
    FrameMotionOptions plane;
    plane.homography = true;
    int failed = -1;
    const ShakeSummary h = residualShake(frameToFramePath(frames, plane, &failed), size, lp);
    EXPECT_EQ(failed, 0);
    const ShakeSummary s = residualShake(frameToFramePath(frames, {}, &failed), size, lp);
    EXPECT_EQ(failed, 0);
    std::printf("[ figures  ] oblique view, ground still at the centre: truth %.4f px (corners %.4f), homography %.4f "
                "(corners %.4f), similarity %.4f\n",
                want.rms, want.corner_rms, h.rms, h.corner_rms, s.rms);
    EXPECT_LT(want.rms, 0.01);
    EXPECT_GT(want.corner_rms, 0.5);  // the perspective does sway
    EXPECT_LT(h.rms, 0.05);
    EXPECT_NEAR(h.corner_rms, want.corner_rms, 0.05 * want.corner_rms);
    EXPECT_GT(s.rms, 0.1);
    EXPECT_GT(s.rms, 5 * h.rms);
}
