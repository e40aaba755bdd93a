#include "metrics_engine.hpp"

#include "parallel.hpp"
#include "progress.hpp"
#include "video_io.hpp"
#include "view_path_measure.hpp"

#include "aeroeval/picture_mask.hpp"
#include "aeroeval/psnr.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace aeroeval::cli {
namespace {

// Luma 8-bit descriptors are what SIFT produces anyway (integer-valued
// floats); keep the reference's as CV_8U to save memory, match as float.
SiftFeatures compact(SiftFeatures f) {
    cv::Mat d;
    f.desc.convertTo(d, CV_8U);
    f.desc = d;
    return f;
}

SiftFeatures expand(const SiftFeatures& f) {
    SiftFeatures g;
    g.pts = f.pts;
    f.desc.convertTo(g.desc, CV_32F);
    return g;
}


// What the streaming pass carries from one batch of frames to the next.
struct StreamState {
    cv::Mat prev_y, prev_mask_psnr;
    SiftFeatures prev_feat;
    int k0 = 0;  // frames done
    double share_sum = 0;
};

// Clear errors for missing / non-video files; the size and frame rate; and
// mismatched frame counts when the container says (checked again on the
// decoded frames).
void probeVideo(const std::string& path, const VideoMetrics* ref, const MetricsInputs& in, VideoMetrics& vm) {
    VideoSource probe(path);
    vm.size = cv::Size(probe.info().width, probe.info().height);
    vm.fps = probe.fps();
    const int64_t count = probe.info().frame_count;
    if (count > 0 && ref && ref->frames != count)
        throw InputError("mismatched frame counts: '" + path + "' has " + std::to_string(count) +
                         " frames, its original '" + ref->path + "' " + std::to_string(ref->frames));
    if (count > 0 && in.truth && int64_t(in.truth->truth.size()) != count)
        throw InputError("mismatched frame counts: the ground-truth path has " +
                         std::to_string(in.truth->truth.size()) + " frames, '" + path + "' " + std::to_string(count));
}

void checkBatch(const std::string& path, const VideoMetrics* ref, const VideoMetrics& vm, int k0, int n) {
    if (ref && k0 + n > ref->frames)
        throw InputError("mismatched frame counts: '" + path + "' has more frames than its original '" + ref->path +
                         "' (" + std::to_string(ref->frames) + ")");
    if (ref && ref->size != vm.size)
        throw InputError("'" + path + "' is " + std::to_string(vm.size.width) + "x" + std::to_string(vm.size.height) +
                         " but its original '" + ref->path + "' is " + std::to_string(ref->size.width) + "x" +
                         std::to_string(ref->size.height));
}

// Per frame of a batch: SIFT features, B_t, the real-picture masks, M_t.
struct BatchFigures {
    std::vector<SiftFeatures> feat;
    std::vector<std::optional<Mat3>> B, M;
    std::vector<cv::Mat> mask_psnr, mask_share;
    std::vector<char> geometric;
    explicit BatchFigures(int n) : feat(n), B(n), M(n), mask_psnr(n), mask_share(n), geometric(n, 0) {}
};

BatchFigures frameFigures(const std::vector<cv::Mat>& ys, VideoRole role, const VideoMetrics* ref,
                          const MetricsOptions& opt, const VideoMetrics& vm, const StreamState& st) {
    const int n = int(ys.size());
    BatchFigures b(n);
    parallelFor(n, opt.threads, [&](int i) {
        b.feat[i] = siftFeatures(ys[i], opt.sift);
        const int k = st.k0 + i;
        if (role == VideoRole::Reference) {
            b.B[i] = Mat3::eye();
        } else if (ref) {
            b.B[i] = siftHomography(expand(ref->features[k]), b.feat[i], opt.sift);
        }
        if (b.B[i]) {
            b.mask_psnr[i] = coveredMask(*b.B[i], vm.size, vm.size, opt.picture_inset_px);
            b.mask_share[i] = coveredMask(*b.B[i], vm.size, vm.size, 0.0);
            b.geometric[i] = 1;
        } else {
            // Limited-range black is 16: dark level 16 + 12.
            b.mask_share[i] = pictureMaskFromPixels(ys[i], 28, 2);
            b.mask_psnr[i] = b.mask_share[i];
        }
    });
    parallelFor(n, opt.threads, [&](int i) {
        const SiftFeatures& p = i == 0 ? st.prev_feat : b.feat[i - 1];
        if (st.k0 + i > 0 && opt.stability) b.M[i] = siftHomography(p, b.feat[i], opt.sift);
    });
    return b;
}

// One batch of decoded luma frames into vm (the PSNR curves, shares, B_t, M_t).
void analyseBatch(const std::vector<cv::Mat>& ys, VideoRole role, const VideoMetrics* ref, const MetricsOptions& opt,
                  VideoMetrics& vm, StreamState& st) {
    const int n = int(ys.size());
    const BatchFigures b = frameFigures(ys, role, ref, opt, vm, st);
    for (int i = 0; i < n; ++i) {
        const int k = st.k0 + i;
        const cv::Mat& py = i == 0 ? st.prev_y : ys[i - 1];
        const cv::Mat& pm = i == 0 ? st.prev_mask_psnr : b.mask_psnr[i - 1];
        if (k > 0) {
            vm.psnr.push_back(psnr(py, ys[i]));
            cv::Mat both = pm & b.mask_psnr[i];
            vm.psnr_picture.push_back(psnr(py, ys[i], both));
        }
        const double share = maskShare(b.mask_share[i]);
        vm.picture_share.push_back(share);
        st.share_sum += share;
        vm.share_min = std::min(vm.share_min, share);
        vm.B.push_back(b.B[i]);
        vm.M.push_back(b.M[i]);
        vm.geometric_mask.push_back(b.geometric[i]);
        vm.geometric_frames += b.geometric[i];
        if (role == VideoRole::Reference) vm.features.push_back(compact(b.feat[i]));
    }
    st.prev_y = ys[n - 1];
    st.prev_mask_psnr = b.mask_psnr[n - 1];
    st.prev_feat = b.feat[n - 1];
    st.k0 += n;
}

// After the last frame: the frame count checks and the whole-clip figures of the streaming pass.
void finishStream(const std::string& path, const VideoMetrics* ref, const StreamState& st, bool stability,
                  VideoMetrics& vm) {
    vm.frames = st.k0;
    if (vm.frames == 0) throw InputError("no frame could be decoded from '" + path + "'");
    if (ref && vm.frames != ref->frames)
        throw InputError("mismatched frame counts: '" + path + "' has " + std::to_string(vm.frames) +
                         " frames, its original '" + ref->path + "' " + std::to_string(ref->frames));
    vm.itf = meanPsnr(vm.psnr);
    vm.itf_picture = meanPsnr(vm.psnr_picture);
    vm.share_mean = st.share_sum / vm.frames;
    if (vm.role == VideoRole::Output) {
        vm.have_crop = true;
        vm.crop = cropAndDistortion(vm.B);
    }
    vm.have_stability = stability;
    if (stability) vm.stability = stabilityScore(vm.M);
}

// The view path: registered to the still, or the original's true camera
// carried over by B_t, or accumulated frame-to-frame motion.
std::vector<std::optional<Mat3>> viewPath(const std::string& path, const MetricsInputs& in, const MetricsOptions& opt,
                                          VideoMetrics& vm) {
    std::vector<std::optional<Mat3>> view;
    if (in.still) {
        if (opt.progress) progressUpdate(opt.label + ": registering to the still");
        VideoSource src(path);
        PathMeasureOptions po;
        po.reg = in.still;
        po.threads = opt.threads;
        const MeasuredPath mp = measureViewPath(src, path, po);
        if (mp.gave_up) throw InputError("the still does not register with '" + path + "'");
        view = mp.path;
        vm.shake_mode = "still";
    } else if (in.truth && (vm.role == VideoRole::Reference || vm.role == VideoRole::Output)) {
        // The original's true camera, carried to this video by B_t.
        for (int k = 0; k < vm.frames; ++k)
            view.push_back(vm.B[k] ? std::optional<Mat3>(normalised(*vm.B[k] * in.truth->truth[k])) : std::nullopt);
        vm.shake_mode = "truth+B";
    } else {
        if (opt.progress) progressUpdate(opt.label + ": frame-to-frame motion");
        VideoSource src(path);
        PathMeasureOptions po;
        po.threads = opt.threads;
        view = measureViewPath(src, path, po).path;
        vm.shake_mode = "frame-to-frame";
    }
    return view;
}

void measureShake(const std::string& path, const MetricsInputs& in, const MetricsOptions& opt, VideoMetrics& vm) {
    if (in.truth && int(in.truth->truth.size()) != vm.frames)
        throw InputError("mismatched frame counts: the ground-truth path has " + std::to_string(in.truth->truth.size()) +
                         " frames, '" + path + "' " + std::to_string(vm.frames));
    vm.lowpass.window = opt.window > 0 ? opt.window : defaultWindow(vm.fps);
    vm.lowpass.window = vm.lowpass.effectiveWindow();
    if (!in.shake) return;
    const std::vector<std::optional<Mat3>> view = viewPath(path, in, opt, vm);
    if (int(view.size()) != vm.frames)
        throw InputError("'" + path + "': the view path has " + std::to_string(view.size()) + " frames, the luma " +
                         std::to_string(vm.frames));
    vm.shake = residualShake(view, vm.size, vm.lowpass);
    vm.have_shake = true;
    if (in.truth && vm.shake_mode != "frame-to-frame" && std::any_of(view.begin(), view.end(), [](auto& v) { return bool(v); })) {
        vm.motion = outputMotion(view, in.truth->intended, vm.size);
        vm.have_motion = true;
    }
}

// Tracks given in this output's frames, mapped back to the original's with B_t^-1.
std::vector<MotRow> tracksInOriginal(const std::vector<MotRow>& tracks, VideoMetrics& vm) {
    std::vector<MotRow> mapped = tracks;
    for (MotRow& r : mapped) {
        const int k = r.frame - 1;
        if (k < 0 || k >= vm.frames || !vm.B[k]) {
            ++vm.tracks_unmapped;
            continue;
        }
        // MOT 1-based edge coordinates -> pixel-centre coordinates: -1.5.
        const Mat3 inv = vm.B[k]->inv();
        const double x0 = r.box.x - 1.5, y0 = r.box.y - 1.5, x1 = x0 + r.box.width, y1 = y0 + r.box.height;
        double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
        for (const cv::Point2d q : {cv::Point2d(x0, y0), cv::Point2d(x1, y0), cv::Point2d(x1, y1), cv::Point2d(x0, y1)}) {
            const cv::Point2d p = apply(inv, q);
            u0 = std::min(u0, p.x), u1 = std::max(u1, p.x), v0 = std::min(v0, p.y), v1 = std::max(v1, p.y);
        }
        r.box = cv::Rect2d(u0 + 1.5, v0 + 1.5, u1 - u0, v1 - v0);
    }
    return mapped;
}

void scoreDetection(const std::string& path, const MetricsInputs& in, const MetricsOptions& opt, VideoMetrics& vm) {
    if (!in.gt || !in.tracks) return;
    std::vector<MotRow> mapped;
    const std::vector<MotRow>* tracks = in.tracks;
    if (opt.tracks_in_output && vm.role == VideoRole::Output) {
        mapped = tracksInOriginal(*in.tracks, vm);
        tracks = &mapped;
    }
    try {
        vm.detection = evaluateDetections(*in.gt, *tracks, vm.frames, opt.iou);
    } catch (const std::invalid_argument& e) {
        throw InputError(std::string("detection: ") + e.what() + " ('" + path + "' has " + std::to_string(vm.frames) +
                         " frames)");
    }
    // Speeds over the ground where the clip's true path is known (synth).
    if (in.truth && static_cast<int>(in.truth->truth.size()) >= vm.frames)
        setGroundSpeeds(vm.detection, *in.gt, in.truth->truth);
    vm.have_detection = true;
}

}  // namespace

std::vector<MotRow> readMotFile(const std::string& path, MotKind kind) {
    std::ifstream f(path);
    if (!f) throw InputError(std::string(kind == MotKind::GroundTruth ? "ground truth" : "tracks") + " file '" + path +
                             "' cannot be read");
    try {
        return readMot(f, kind, path);
    } catch (const std::runtime_error& e) {
        throw InputError(e.what());
    }
}

int64_t containerFrames(const std::string& path) {
    VideoSource probe(path);
    return probe.info().frame_count;
}

PathRecord readPathFile(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw InputError("ground-truth path CSV '" + path + "' cannot be read");
    try {
        return readPathCsv(f);
    } catch (const std::exception& e) {
        throw InputError("ground-truth path CSV '" + path + "': " + e.what());
    }
}

VideoMetrics analyseVideo(const std::string& path, VideoRole role, const MetricsInputs& in,
                          const MetricsOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    VideoMetrics vm;
    vm.path = path;
    vm.role = role;
    const VideoMetrics* ref = role == VideoRole::Output ? in.reference : nullptr;
    if (role == VideoRole::Output && !ref) throw std::logic_error("analyseVideo: Output role needs a reference");
    probeVideo(path, ref, in, vm);
    cv::setNumThreads(1);
    VideoSource luma(path, media::PixelFormat::GRAY8);
    const int batch = 16;
    std::vector<cv::Mat> ys;
    StreamState st;
    bool more = true;
    vm.share_min = 1.0;
    while (more) {
        ys.clear();
        cv::Mat y;
        while (int(ys.size()) < batch && (more = luma.next(y))) {
            if (y.size() != vm.size) throw InputError("video '" + path + "' changes frame size mid-stream");
            ys.push_back(y.clone());
        }
        const int n = int(ys.size());
        if (n == 0) break;
        checkBatch(path, ref, vm, st.k0, n);
        analyseBatch(ys, role, ref, opt, vm, st);
        if (opt.progress)
            progressUpdate(opt.label + ": frame " + std::to_string(st.k0) +
                           (ref ? " of " + std::to_string(ref->frames) : std::string()));
    }
    vm.luma_native = luma.asStored();
    finishStream(path, ref, st, opt.stability, vm);
    measureShake(path, in, opt, vm);
    scoreDetection(path, in, opt, vm);
    if (opt.progress) progressDone();
    vm.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return vm;
}

}  // namespace aeroeval::cli
