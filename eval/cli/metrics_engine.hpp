// metrics_engine.hpp — every figure of `aeroeval metrics` for one video file,
// shared by `metrics` and `compare` (which analyses each clip's original once
// and reuses its features for every system's output).
//
// Pass 1 streams the video's luma (video_io.hpp, GRAY8): SIFT features per frame,
// B_t (original frame t -> this frame t) when an original is given, M_t
// (frame t-1 -> t), the real-picture masks and the PSNR curves. Pass 2 (when
// asked) measures the view path for the residual shake with the one
// implementation behind `aeroeval shake` (view_path_measure.hpp, shake.hpp).
// Detection scores come from detection.hpp.
#pragma once

#include "args.hpp"

#include "aeroeval/detection.hpp"
#include "aeroeval/liu.hpp"
#include "aeroeval/lowpass.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/output_motion.hpp"
#include "aeroeval/path_csv.hpp"
#include "aeroeval/shake.hpp"
#include "aeroeval/still_registration.hpp"

#include <optional>
#include <string>
#include <vector>

namespace aeroeval::cli {

struct MetricsOptions {
    int threads = 1;
    SiftPairOptions sift;  // max_features defaults to 1000 in the CLI
    double iou = 0.2;
    int window = 0;        // residual-shake low-pass window (0: the fps default)
    int shake_max_side = 480;
    double picture_inset_px = 2.0;  // inset of the geometric mask used for the masked PSNR
    // Tracks given in the coordinates of this (output) video's frames: map them
    // back to the original's frames (where the ground truth lives) with B_t^-1.
    bool tracks_in_output = false;
    bool stability = true;          // M_t (frame t-1 -> t) and the stability score; off: compare --measures shake
    bool progress = false;          // a progress line on stderr
    std::string label;              // for the progress line
};

// --threads, --iou and --sift-features, as `metrics` and `compare` take them
// (metrics_options.cpp); throws UsageError.
MetricsOptions parseMetricsOptions(const Args& a);

enum class VideoRole {
    Standalone,  // no original: real picture from pixels (flat dark border regions)
    Reference,   // the original itself: B_t = identity, features kept for outputs
    Output,      // a stabilizer's output of a Reference
};

struct VideoMetrics {
    std::string path;
    VideoRole role = VideoRole::Standalone;
    int frames = 0;
    cv::Size size;
    double fps = 30;
    bool luma_native = true;  // Y plane as stored (else converted by swscale)
    // Per pair k = (frame k, frame k+1), N-1 values.
    std::vector<double> psnr, psnr_picture;
    // Per frame, N values.
    std::vector<double> picture_share;
    std::vector<std::optional<Mat3>> B;       // original t -> this t (Output role)
    std::vector<std::optional<Mat3>> M;       // this t-1 -> this t (M[0] unset)
    std::vector<char> geometric_mask;         // 1: mask from B_t, 0: from pixels
    double itf = 0, itf_picture = 0, share_mean = 0, share_min = 0;
    int geometric_frames = 0;
    bool have_crop = false;
    LiuCropDistortion crop;
    bool have_stability = false;
    StabilityScore stability;
    // Residual shake.
    bool have_shake = false;
    std::string shake_mode;  // "still", "truth+B", "frame-to-frame"
    ShakeSummary shake;
    LowPassSpec lowpass;
    // The view's motion against the intended camera (needs the truth's path).
    bool have_motion = false;
    OutputMotion motion;
    // Detection.
    bool have_detection = false;
    DetectionSummary detection;
    int tracks_unmapped = 0;  // tracks_in_output: boxes of frames without B_t (kept as given)
    double seconds = 0;
    std::vector<SiftFeatures> features;  // Reference role only
};

struct MetricsInputs {
    const VideoMetrics* reference = nullptr;  // for VideoRole::Output
    const StillRegistrar* still = nullptr;    // residual shake, still mode
    const PathRecord* truth = nullptr;        // the original's true path (synth CSV)
    const std::vector<MotRow>* gt = nullptr;
    const std::vector<MotRow>* tracks = nullptr;
    bool shake = true;  // measure the residual shake (frame-to-frame when nothing better is given)
};

// Throws InputError on unreadable input, mismatched frame counts, bad
// ground truth; returns exit code 3 conditions as InputError too (message
// says the still does not register).
VideoMetrics analyseVideo(const std::string& path, VideoRole role, const MetricsInputs& in,
                          const MetricsOptions& opt);

// The frame count the container states (-1 if it does not); throws
// InputError for missing / non-video files.
int64_t containerFrames(const std::string& path);

// Reads a MOTChallenge file, errors as InputError naming the file and line.
std::vector<MotRow> readMotFile(const std::string& path, MotKind kind);
PathRecord readPathFile(const std::string& path);

}  // namespace aeroeval::cli
