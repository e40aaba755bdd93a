// aeroeval shake — residual shake of any stabilizer's output, from its video alone.
#include "args.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "parallel.hpp"
#include "video_io.hpp"
#include "synth_io.hpp"
#include "view_path_measure.hpp"

#include "aeroeval/frame_motion.hpp"
#include "aeroeval/lowpass.hpp"
#include "aeroeval/path_csv.hpp"
#include "aeroeval/shake.hpp"
#include "aeroeval/photometric_validity.hpp"
#include "aeroeval/still_registration.hpp"
#include "aeroeval/synth.hpp"

#include "aerostab_common/mask_file.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

namespace aeroeval::cli {

const char* const kShakeUsage =
    "usage: aeroeval shake VIDEO [--image STILL] [options]\n"
    "\n"
    "Residual shake of VIDEO's view path: how far (in VIDEO's own pixels) the view\n"
    "at the frame centre and corners is from its own low-passed path.\n"
    "  with --image: every frame is registered to the world still STILL (SIFT,\n"
    "    ratio 0.75, RANSAC homography, weighted re-fit, LK photometric refinement);\n"
    "    the path is absolute: this is the figure to compare stabilizers with.\n"
    "  without:      frame-to-frame motion (GFTT + pyramidal LK + 4-DOF similarity,\n"
    "    or with --motion homography the dominant plane's homography; accumulated\n"
    "    from frame 0): a 'jitter' figure usable on real footage.\n"
    "\n"
    "Metric: for probe points q (centre, 4 corners), p(k) = H_k^-1 q is the world\n"
    "point seen at q; s(k) = centred low-pass of p over the window (box = moving\n"
    "average; fitted as a local line so failed frames do not bias it); deviation\n"
    "d(k) = H_k s(k) - q in output px. Frames whose full window does not fit in the\n"
    "clip are not scored. shake = sqrt(mean |d_centre|^2); also x, y, and the\n"
    "corner mean/RMS (which see rotation and zoom shake too).\n"
    "\n"
    "options:\n"
    "  --image STILL        register to this world still (else frame-to-frame mode)\n"
    "  --window N           low-pass window in frames, odd: an even N means N+1\n"
    "                       (default 2*round(fps/2)+1: 31 at 30 fps, about 1 s)\n"
    "  --filter box|gauss   low-pass kernel (default box; gauss: sigma = (N-1)/6)\n"
    "  --csv FILE           per-frame figures\n"
    "  --json FILE          summary figures as JSON ('-' = stdout; the summary then goes to stderr)\n"
    "  --truth PATH.csv     also compare with a synth path CSV (registration error, true shake)\n"
    "  --max-side N         detect SIFT / track on frames downscaled to this longer side\n"
    "                       (still mode default 480, the LK refinement stays at full\n"
    "                       resolution; frame-to-frame default 0 = full size)\n"
    "  --motion M           frame-to-frame mode: similarity (default) or homography (the\n"
    "                       dominant plane, the ground of an oblique view with depth, where\n"
    "                       the similarity mixes the ground, the roofs and the perspective)\n"
    "  --no-refine          still mode: skip the LK photometric refinement\n"
    "  --min-registered F   still mode: fail (exit 3) below this fraction of frames registered (default 0.5)\n"
    "  --validity           still mode: also the photometric validity, the share of each\n"
    "                       frame's pixels that agree with the world still rendered through\n"
    "                       the frame's registration (grey levels after a 1 px Gaussian blur\n"
    "                       within --tolerance, default 8): picture, whatever made it (a\n"
    "                       correct border fill counts, black, smeared or ghosted ones do not)\n"
    "  --mask FILE          with --validity: aerohost --mask's validity masks of VIDEO; adds\n"
    "                       the shares of own-frame, filled and empty pixels and the\n"
    "                       validity of each kind\n"
    "  --tolerance T        --validity's tolerance in grey levels (default 8)\n"
    "  --synth \"OPTIONS\"    with --validity: the aeroeval synth options VIDEO's original was\n"
    "                       made with (e.g. \"--scene hover --frames 240\"): the truth then shows\n"
    "                       the clip's moving and parked objects where they are in each frame\n"
    "                       (without it they are not in the still, so they count as invalid)\n"
    "  --threads N          worker threads (default: all cores)\n"
    "  --quiet              no human-readable summary\n";

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct PerFrameExtra {
    int inliers = 0;
    bool refined = false;
    bool guided = false;
    double truth_err = -1;  // mean corner error vs the truth CSV (still: absolute; f2f: pair motion)
};

// What the command line asks for.
struct ShakeRequest {
    std::string video;
    std::optional<std::string> image, json_path;
    bool still_mode = false;
    bool homography = false;  // frame-to-frame: the pair's homography
    int threads = 1, max_side = 0;
    double min_registered = 0.5;
    LowPassSpec lp;
};

// The measured view path and its figures.
struct ShakeRun {
    double fps = 30;
    cv::Size size;
    int n = 0;          // frames
    int failed = 0;     // unregistered frames (still) or failed pairs (frame-to-frame)
    ShakeSummary s;
    std::vector<std::optional<Mat3>> path;
    std::vector<PerFrameExtra> extra;
    std::vector<std::string> warnings;  // the decoder's
    double setup_s = 0, total_s = 0;
};

// --validity (and --mask): the photometric validity and, with the masks, what each kind of pixel scores.
struct ValidityRun {
    bool done = false;
    int frames = 0;           // registered frames compared
    double valid = 0, valid_min = 1;  // share of valid pixels: mean over the frames, the worst frame
    bool masks = false;
    double share[3] = {0, 0, 0};   // empty, filled, own frame: mean share of the pixels
    double kind_valid[3] = {-1, -1, -1};  // share of the pixels of each kind that are valid (-1: none)
};

// The comparison with a synth path CSV (--truth).
struct TruthComparison {
    double err_mean = -1, err_max = -1, shake = -1, corner_rms = -1;
};

ShakeRequest parseRequest(const Args& a) {
    if (a.positional().size() != 1) throw UsageError("expected exactly one VIDEO argument");
    ShakeRequest q;
    q.video = a.positional()[0];
    q.image = a.get("--image");
    q.still_mode = q.image.has_value();
    q.threads = a.integer("--threads", defaultThreads());
    if (q.threads < 1 || q.threads > 256) throw UsageError("--threads must be 1..256");
    q.max_side = a.integer("--max-side", q.still_mode ? StillRegOptions().frame_max_side : 0);
    if (q.max_side < 0 || (q.max_side > 0 && q.max_side < 64)) throw UsageError("--max-side must be 0 or >= 64");
    q.min_registered = a.num("--min-registered", 0.5);
    if (auto m = a.get("--motion")) {
        if (*m != "similarity" && *m != "homography") throw UsageError("--motion must be similarity or homography");
        if (q.still_mode) throw UsageError("--motion is for the frame-to-frame mode (without --image)");
        q.homography = *m == "homography";
    }
    if (auto f = a.get("--filter")) {
        auto k = parseLowPass(*f);
        if (!k) throw UsageError("--filter must be box or gauss");
        q.lp.kind = *k;
    }
    q.json_path = a.get("--json");
    return q;
}

std::optional<PathRecord> readTruth(const Args& a) {
    std::optional<PathRecord> truth;
    if (auto t = a.get("--truth")) {
        std::ifstream f(*t);
        if (!f) throw InputError("cannot read truth path CSV '" + *t + "'");
        try {
            truth = readPathCsv(f);
        } catch (const std::exception& e) {
            throw InputError("truth path CSV '" + *t + "': " + e.what());
        }
    }
    return truth;
}

// Measures the view path; false (the message printed) when the still does not register.
bool measure(const Args& a, ShakeRequest& q, ShakeRun& run) {
    const auto t0 = std::chrono::steady_clock::now();
    VideoSource src(q.video);
    run.fps = src.fps();
    q.lp.window = a.integer("--window", defaultWindow(run.fps));
    if (q.lp.window < 3 || q.lp.window > 100001) throw UsageError("--window must be 3..100001");
    q.lp.window = q.lp.effectiveWindow();
    run.size = cv::Size(src.info().width, src.info().height);

    // Our threads do the parallelism; keep OpenCV's own pool out of the way.
    cv::setNumThreads(1);

    std::optional<StillRegistrar> reg;
    if (q.still_mode) {
        StillRegOptions o;
        o.frame_max_side = q.max_side;
        o.flow_refine = !a.flag("--no-refine");
        reg.emplace(readStill(*q.image), o);
        if (reg->stillKeypoints() < 20)
            throw InputError("still image '" + *q.image + "' has too few features (" +
                             std::to_string(reg->stillKeypoints()) + " SIFT keypoints) to register to");
    }
    run.setup_s = secondsSince(t0);

    PathMeasureOptions po;
    if (reg) po.reg = &*reg;
    po.motion.max_side = q.max_side;
    po.motion.homography = q.homography;
    po.threads = q.threads;
    po.give_up_early = q.min_registered > 0.0;
    const MeasuredPath mp = measureViewPath(src, q.video, po);
    if (mp.gave_up) {
        std::fprintf(stderr,
                     "aeroeval shake: error: the still '%s' does not register with '%s': none of the first "
                     "%zu frames registered (giving up)\n",
                     q.image->c_str(), q.video.c_str(), mp.path.size());
        return false;
    }
    run.path = mp.path;
    run.extra.resize(mp.frames.size());
    for (size_t k = 0; k < run.extra.size(); ++k) {
        run.extra[k].inliers = mp.frames[k].inliers;
        run.extra[k].refined = mp.frames[k].refined;
        run.extra[k].guided = mp.frames[k].guided;
    }
    run.n = int(run.path.size());
    if (run.n == 0) throw InputError("no frame could be decoded from '" + q.video + "'");
    run.total_s = secondsSince(t0);
    run.warnings = src.warnings();

    run.s = residualShake(run.path, run.size, q.lp);
    run.failed = q.still_mode ? run.s.failed : mp.failed_pairs;
    if (q.still_mode && (run.s.registered == 0 || run.s.registered < q.min_registered * run.n)) {
        std::fprintf(stderr,
                     "aeroeval shake: error: the still '%s' does not register with '%s': %d of %d frames registered "
                     "(need %.0f%%)\n",
                     q.image->c_str(), q.video.c_str(), run.s.registered, run.n, 100.0 * q.min_registered);
        return false;
    }
    return true;
}

ValidityRun measureValidity(const Args& a, const ShakeRequest& q, const ShakeRun& run) {
    ValidityRun v;
    if (!a.flag("--validity")) return v;
    PhotometricOptions po;
    po.tolerance = a.num("--tolerance", po.tolerance);
    if (!(po.tolerance >= 0 && po.tolerance <= 255)) throw UsageError("--tolerance must be 0..255");
    std::vector<Mat3> registered;
    for (const auto& h : run.path)
        if (h) registered.push_back(*h);
    if (registered.empty()) return v;
    const cv::Mat still = readStill(*q.image);
    Renderer renderer(still, minScale(registered));
    if (auto sa = a.get("--synth")) {
        // The clip's own scene: its moving and parked objects, where they are in each frame.
        std::vector<std::string> tokens;
        std::istringstream in(*sa);
        for (std::string t; in >> t;) tokens.push_back(t);
        SynthConfig cfg;
        MoverConfig mc;
        parseSynthConfig(synthArgs(tokens), cfg, mc);
        if (mc.any()) {
            SynthPath path;
            try {
                path = planPath(cfg, still.size());
            } catch (const std::invalid_argument& e) {
                throw UsageError(std::string("--synth: ") + e.what());
            }
            renderer.addLayer(std::make_shared<ObjectLayer>(planObjects(mc, path, cfg.seed)));
        }
    }
    std::unique_ptr<aerostab_common::MaskFileReader> masks;
    if (auto m = a.get("--mask")) {
        masks.reset(new aerostab_common::MaskFileReader(*m));
        if (!masks->error().empty()) throw InputError(masks->error());
        if (masks->width() != run.size.width || masks->height() != run.size.height)
            throw InputError("mask file '" + *m + "' is " + std::to_string(masks->width()) + "x" +
                             std::to_string(masks->height()) + ", the video " + std::to_string(run.size.width) + "x" +
                             std::to_string(run.size.height));
        v.masks = true;
    }
    VideoSource src(q.video);
    double kind_n[3] = {0, 0, 0}, kind_ok[3] = {0, 0, 0};
    constexpr int kBatch = 16;
    for (int k0 = 0; k0 < run.n; k0 += kBatch) {
        const int n = std::min(kBatch, run.n - k0);
        std::vector<cv::Mat> frames(n), mask(n), valid(n);
        for (int i = 0; i < n; ++i) {
            if (!src.next(frames[i])) throw InputError("'" + q.video + "' gave fewer frames the second time");
            if (!masks) continue;
            int64_t index = -1;
            std::vector<uint8_t> m;
            if (!masks->next(index, m))
                throw InputError(masks->error().empty() ? "the mask file has fewer frames than the video" : masks->error());
            if (index != k0 + i)
                throw InputError("the mask file's frame " + std::to_string(index) + " comes where frame " +
                                 std::to_string(k0 + i) + " is due");
            mask[i] = cv::Mat(run.size, CV_8U, m.data()).clone();
        }
        parallelFor(n, q.threads, [&](int i) {
            const auto& h = run.path[size_t(k0 + i)];
            if (!h) return;
            const cv::Mat truth = renderer.render(*h, run.size, k0 + i, 0.0, 0);
            valid[i] = photometricValidMask(frames[i], truth, po);
        });
        for (int i = 0; i < n; ++i) {
            if (valid[i].empty()) continue;
            const double share = double(cv::countNonZero(valid[i])) / double(valid[i].total());
            v.valid += share;
            v.valid_min = std::min(v.valid_min, share);
            ++v.frames;
            if (!masks) continue;
            for (int kind = 0; kind < 3; ++kind) {
                const cv::Mat is = mask[i] == kind;
                const double cnt = cv::countNonZero(is);
                v.share[kind] += cnt / double(is.total());
                kind_n[kind] += cnt;
                kind_ok[kind] += cv::countNonZero(is & valid[i]);
            }
        }
    }
    if (v.frames > 0) {
        v.valid /= v.frames;
        for (int kind = 0; kind < 3; ++kind) {
            v.share[kind] /= v.frames;
            if (kind_n[kind] > 0) v.kind_valid[kind] = kind_ok[kind] / kind_n[kind];
        }
    }
    v.done = true;
    return v;
}

TruthComparison compareWithTruth(const PathRecord& truth, const ShakeRequest& q, ShakeRun& run) {
    TruthComparison tc;
    const int n = run.n;
    if (int(truth.truth.size()) != n) {
        std::fprintf(stderr, "aeroeval shake: warning: truth path has %zu frames, video %d; comparison skipped\n",
                     truth.truth.size(), n);
        return tc;
    }
    double sum = 0;
    int cnt = 0;
    tc.err_max = 0;
    for (int k = 0; k < n; ++k) {
        CornerError e;
        if (q.still_mode) {
            if (!run.path[k]) continue;
            e = cornerError(truth.truth[k], *run.path[k], run.size);
        } else {
            if (k == 0) continue;
            const Mat3 tm = truth.truth[k] * truth.truth[k - 1].inv();
            const Mat3 em = *run.path[k] * run.path[k - 1]->inv();
            // Pair motion compared as world->frame maps with frame k-1 as the world.
            e = cornerError(tm, em, run.size);
        }
        run.extra[k].truth_err = e.mean;
        sum += e.mean;
        tc.err_max = std::max(tc.err_max, e.max);
        ++cnt;
    }
    tc.err_mean = cnt ? sum / cnt : 0.0;
    const ShakeSummary ts = residualShake(truth.truth, run.size, q.lp);
    tc.shake = ts.rms;
    tc.corner_rms = ts.corner_rms;
    return tc;
}

void writeCsv(const std::string& path, const ShakeRun& run) {
    std::ofstream f(path);
    if (!f) throw InputError("cannot write per-frame CSV '" + path + "'");
    f << "frame,registered,scored,world_cx,world_cy,scale,dev_x,dev_y,corner_mean,inliers,refined,truth_corner_err\n";
    char buf[256];
    for (int k = 0; k < run.n; ++k) {
        const FrameShake& fs = run.s.per_frame[k];
        const PerFrameExtra& x = run.extra[k];
        std::snprintf(buf, sizeof buf, "%d,%d,%d,%.4f,%.4f,%.6f,%.4f,%.4f,%.4f,%d,%d,%s\n", k, fs.registered ? 1 : 0,
                      fs.scored ? 1 : 0, fs.world_centre.x, fs.world_centre.y, fs.scale, fs.centre_dev.x,
                      fs.centre_dev.y, fs.corner_mean, x.inliers, x.refined ? 1 : 0,
                      x.truth_err >= 0 ? std::to_string(x.truth_err).c_str() : "");
        f << buf;
    }
    if (!f) throw InputError("cannot write per-frame CSV '" + path + "'");
}

void writeShakeJson(const std::string& path, const ShakeRequest& q, const ShakeRun& run, const TruthComparison& tc,
                    const ValidityRun& v, int refined, int guided) {
    const ShakeSummary& s = run.s;
    JsonObject j;
    j.add("mode", q.still_mode ? "still" : "frame-to-frame").add("video", q.video);
    if (!q.still_mode) j.add("motion", q.homography ? "homography" : "similarity");
    if (q.still_mode) j.add("still", *q.image);
    j.add("width", run.size.width).add("height", run.size.height).add("fps", run.fps).add("frames", run.n);
    j.add("registered", q.still_mode ? s.registered : run.n - run.failed).add("failed", run.failed).add("scored", s.scored);
    j.add("lowpass", lowPassName(q.lp.kind)).add("window", q.lp.window);
    j.add("shake_px", s.rms).add("shake_x_px", s.rms_x).add("shake_y_px", s.rms_y);
    j.add("corner_mean_px", s.corner_mean).add("corner_rms_px", s.corner_rms).add("max_dev_px", s.max_dev);
    j.add("mean_scale", s.mean_scale);
    if (q.still_mode) j.add("refined", refined).add("guided", guided);
    if (tc.err_mean >= 0) {
        j.add("truth_corner_err_mean_px", tc.err_mean).add("truth_corner_err_max_px", tc.err_max);
        j.add("truth_shake_px", tc.shake).add("truth_corner_rms_px", tc.corner_rms);
    }
    if (v.done) {
        j.add("photometric_valid", v.valid, 6).add("photometric_valid_min", v.valid_min, 6).add("validity_frames", v.frames);
        if (v.masks) {
            j.add("mask_own", v.share[2], 6).add("mask_filled", v.share[1], 6).add("mask_empty", v.share[0], 6);
            j.add("own_valid", v.kind_valid[2], 6).add("filled_valid", v.kind_valid[1], 6).add("empty_valid", v.kind_valid[0], 6);
        }
    }
    j.add("seconds", run.total_s, 4);
    writeJson(j, path);
}

void printSummary(FILE* human, const ShakeRequest& q, const ShakeRun& run, const TruthComparison& tc,
                  const ValidityRun& v, int refined, int guided) {
    const ShakeSummary& s = run.s;
    const bool still_mode = q.still_mode;
    std::fprintf(human, "aeroeval shake: mode = %s\n",
                 still_mode ? "STILL (each frame registered to the world still)"
                 : q.homography ? "FRAME-TO-FRAME (accumulated consecutive-frame homographies; no still given)"
                                : "FRAME-TO-FRAME (accumulated consecutive-frame similarities; no still given)");
    std::fprintf(human, "video: %s %dx%d, %d frames, %.4g fps%s%s\n", q.video.c_str(), run.size.width,
                 run.size.height, run.n, run.fps, still_mode ? "; still: " : "", still_mode ? q.image->c_str() : "");
    if (still_mode)
        std::fprintf(human, "registered %d, failed %d (guided matching %d, LK-refined %d)\n", s.registered,
                     run.failed, guided, refined);
    else
        std::fprintf(human, "frame pairs estimated %d, failed %d (previous motion reused)\n", run.n - 1 - run.failed,
                     run.failed);
    std::fprintf(human, "low-pass: %s, window %d frames (%.2f s); scored %d frames (the first and last %d are not)\n",
                 lowPassName(q.lp.kind), q.lp.window, q.lp.window / run.fps, s.scored, q.lp.halfWidth());
    std::fprintf(human, "residual shake (RMS, output px): total %.3f  x %.3f  y %.3f\n", s.rms, s.rms_x, s.rms_y);
    std::fprintf(human, "corners: mean displacement %.3f px, RMS %.3f px; max centre deviation %.3f px\n",
                 s.corner_mean, s.corner_rms, s.max_dev);
    std::fprintf(human, "mean view scale %.4f (%s)\n", s.mean_scale,
                 still_mode ? "output px per still px" : "relative to frame 0");
    if (tc.err_mean >= 0) {
        std::fprintf(human, "vs truth CSV: %s corner error mean %.4f px, max %.4f px; "
                            "true-path shake %.3f px (corners %.3f)\n",
                     still_mode ? "registration" : "pair-motion", tc.err_mean, tc.err_max, tc.shake, tc.corner_rms);
    }
    if (v.done) {
        std::fprintf(human, "photometric validity: %.4f of the pixels agree with the still (worst frame %.4f; %d frames)\n",
                     v.valid, v.valid_min, v.frames);
        if (v.masks)
            std::fprintf(human,
                         "masks: own frame %.4f (valid %.4f), filled %.4f (valid %.4f), empty %.4f (valid %.4f)\n",
                         v.share[2], v.kind_valid[2], v.share[1], v.kind_valid[1], v.share[0], v.kind_valid[0]);
    }
    std::fprintf(human, "time: %.1f s (%.1f frames/s, %d threads; setup %.2f s)\n", run.total_s,
                 run.total_s > 0 ? run.n / run.total_s : 0.0, q.threads, run.setup_s);
    for (const std::string& w : run.warnings) std::fprintf(stderr, "aeroeval shake: decoder warning: %s\n", w.c_str());
}

}  // namespace

int runShake(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--image", "--window", "--filter", "--csv", "--json", "--truth", "--max-side", "--motion", "--threads",
                  "--min-registered", "--mask", "--tolerance", "--synth"},
                 {"--quiet", "--no-refine", "--validity"});
    ShakeRequest q = parseRequest(a);
    const bool json_stdout = q.json_path && *q.json_path == "-";
    FILE* human = json_stdout ? stderr : stdout;
    const std::optional<PathRecord> truth = readTruth(a);
    if (!a.flag("--validity") && (a.get("--mask") || a.get("--tolerance") || a.get("--synth")))
        throw UsageError("--mask, --tolerance and --synth go with --validity");
    if (a.flag("--validity") && !q.still_mode) throw UsageError("--validity needs --image (the world still)");
    ShakeRun run;
    if (!measure(a, q, run)) return 3;
    const TruthComparison tc = truth ? compareWithTruth(*truth, q, run) : TruthComparison();
    const ValidityRun validity = measureValidity(a, q, run);
    if (auto c = a.get("--csv")) writeCsv(*c, run);
    int refined = 0, guided = 0;
    for (const auto& e : run.extra) {
        refined += e.refined;
        guided += e.guided;
    }
    if (q.json_path) writeShakeJson(*q.json_path, q, run, tc, validity, refined, guided);
    if (!a.flag("--quiet")) printSummary(human, q, run, tc, validity, refined, guided);
    return 0;
}

}  // namespace aeroeval::cli
