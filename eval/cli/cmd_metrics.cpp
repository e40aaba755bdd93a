// aeroeval metrics — the paper's measures and the modern ones, on any video.
#include "args.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "metrics_engine.hpp"
#include "parallel.hpp"
#include "video_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

namespace aeroeval::cli {

const char* const kMetricsUsage =
    "usage: aeroeval metrics VIDEO [--original IN] [--image STILL] [--gt-path PATH.csv]\n"
    "                              [--tracks T.txt --gt GT.txt [--structure S.txt]] [--iou 0.2]\n"
    "                              [--csv FILE] [--json FILE]\n"
    "\n"
    "Figures of VIDEO (typically a stabilizer's output; IN is what it was given):\n"
    "  PSNR_k = 10 log10(255^2 / MSE(Y_k, Y_k+1)) on luma (the decoded Y plane as\n"
    "    stored; ffmpeg's psnr filter gives the same), ITF = mean_k PSNR_k (eq. 18-20);\n"
    "  the same over the pixels that are real picture in both frames, and the share\n"
    "    of real picture per frame: with --original, the output pixels that B_t\n"
    "    (original frame t -> VIDEO frame t) maps from inside the original frame\n"
    "    (2 px inset for the PSNR); without, flat dark regions touching the edge\n"
    "    are border;\n"
    "  Liu et al. 2013 (SIFT, ratio 0.7, RANSAC 5 px, > 10 matches): cropping ratio\n"
    "    min(mean 1/s_t, 1) with s_t = sqrt(B00^2 + B01^2) (needs --original),\n"
    "    distortion = worst-frame sigma2/sigma1 of B_t's 2x2 part (singular values),\n"
    "    stability score = mean of the translation and rotation low-frequency shares\n"
    "    (5 lowest non-DC bins of |FFT|^2 over the kept half) of the accumulated\n"
    "    frame-to-frame path, also per axis x, y;\n"
    "  residual shake (aeroeval shake's metric): with --image, every frame\n"
    "    registered to the still; else with --gt-path and --original, the original's\n"
    "    true camera carried over by B_t; else frame-to-frame (a jitter figure);\n"
    "  output motion (with --gt-path, not frame-to-frame): D_k = H_k I_k^-1 (H_k the\n"
    "    view above, I_k the intended camera); w_k(q) = D_0 D_k^-1 q - q for the centre\n"
    "    and corners: drift = mean |w_k| (a static camera: how far the output moves\n"
    "    from its first frame), deviation = mean |w_k - mean w| (the output path's\n"
    "    deviation from the intended one, a constant offset allowed). With --original\n"
    "    and no --image, H_k = B_t T_k: a large mover cannot fool it (the output warps\n"
    "    it with the ground); zoom = mean s_t of B_t (output scale / input scale);\n"
    "  detection against MOT ground truth (--tracks and --gt): per frame one-to-one\n"
    "    Hungarian matching at IoU >= --iou, consider-0 GT boxes ignored; summed over\n"
    "    frames: DR = TP/(TP+FN), FAR = FP/(TP+FP), FP per frame; CLEAR-MOT MOTA, MOTP\n"
    "    (mean IoU), ID switches (py-motmetrics 1.4.0 rules); IDF1, IDP, IDR; false\n"
    "    tracks (ids matching no GT box in more than half of their frames) per 100 frames.\n"
    "\n"
    "options:\n"
    "  --original IN        the video VIDEO was made from (same frame count and size)\n"
    "  --image STILL        world still of a synth clip (residual shake, still mode)\n"
    "  --gt-path CSV        synth path CSV of the original (true shake for reference)\n"
    "  --tracks FILE        detections/tracks, MOTChallenge results format\n"
    "  --gt FILE            MOTChallenge ground truth (aeroeval synth --gt-out)\n"
    "  --structure FILE     boxes of static structure (aeroeval synth --structure-out): false tracks\n"
    "                       (a track id whose boxes match no GT box at --iou in more than half of its\n"
    "                       frames) are also counted \"on structure\" when, in more than half of\n"
    "                       their frames, >= 50% of the box lies inside one structure box\n"
    "  --iou T              IoU threshold for a match (default 0.2)\n"
    "  --tracks-origin 1|0  1 (default): the tracks' left/top are 1-based as in MOTChallenge (and\n"
    "                       aeroeval's GT); 0: 0-based (a box at the top-left pixel has left 0)\n"
    "  --tracks-frame F     input (default): the tracks are in the original's frame pixels,\n"
    "                       like the ground truth; output: in VIDEO's frame pixels, mapped\n"
    "                       back with B_t^-1 (needs --original)\n"
    "  --sift-features N    SIFT keypoints per frame, strongest first (default 1000; 0 = all)\n"
    "  --window N           residual-shake low-pass window, frames (default ~1 s)\n"
    "  --no-shake           skip the residual shake\n"
    "  --csv FILE           per-frame figures\n"
    "  --json FILE          summary as JSON ('-' = stdout; the summary then goes to stderr)\n"
    "  --threads N          worker threads (default: all cores)\n"
    "  --progress           a progress line on stderr\n"
    "  --quiet              no human-readable summary\n";

namespace {

std::string fmtNum(double v, const char* f = "%.3f") {
    if (!std::isfinite(v)) return "n/a";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// What the command line asks for.
struct MetricsRequest {
    std::string video;
    std::optional<std::string> original, json_path;
    MetricsOptions opt;
};

// The files it names, read before minutes of work.
struct MetricsFiles {
    std::optional<PathRecord> truth;
    std::optional<std::vector<MotRow>> gt, tracks, structure;
    std::optional<StillRegistrar> still;
};

// The figures.
struct MetricsResult {
    std::optional<VideoMetrics> ref;
    VideoMetrics m;
    std::optional<FalseTrackSummary> false_tracks;
    std::optional<ShakeSummary> true_shake;
};

MetricsRequest parseRequest(const Args& a) {
    if (a.positional().size() != 1) throw UsageError("expected exactly one VIDEO argument");
    MetricsRequest q;
    q.video = a.positional()[0];
    q.original = a.get("--original");
    MetricsOptions& opt = q.opt;
    opt = parseMetricsOptions(a);
    if (opt.sift.max_features < 0) throw UsageError("--sift-features must be >= 0");
    opt.window = a.integer("--window", 0);
    if (opt.window != 0 && (opt.window < 3 || opt.window > 100001)) throw UsageError("--window must be 3..100001");
    opt.progress = a.flag("--progress");
    const auto tracks_path = a.get("--tracks"), gt_file = a.get("--gt");
    const std::string tracks_frame = a.str("--tracks-frame", "input");
    if (tracks_frame != "input" && tracks_frame != "output") throw UsageError("--tracks-frame must be input or output");
    opt.tracks_in_output = tracks_frame == "output";
    if (opt.tracks_in_output && !q.original) throw UsageError("--tracks-frame output needs --original");
    if (bool(tracks_path) != bool(gt_file)) throw UsageError("--tracks and --gt go together");
    const auto structure_file = a.get("--structure");
    if (structure_file && !gt_file) throw UsageError("--structure needs --tracks and --gt");
    if (structure_file && opt.tracks_in_output) throw UsageError("--structure needs --tracks-frame input");
    q.json_path = a.get("--json");
    return q;
}

void readFiles(const Args& a, const MetricsRequest& q, MetricsFiles& in) {
    if (auto p = a.get("--gt-path")) in.truth = readPathFile(*p);
    if (auto s = a.get("--structure")) in.structure = readMotFile(*s, MotKind::GroundTruth);
    if (auto g = a.get("--gt")) {
        in.gt = readMotFile(*g, MotKind::GroundTruth);
        in.tracks = readMotFile(*a.get("--tracks"), MotKind::Results);
        const std::string origin = a.str("--tracks-origin", "1");
        if (origin != "0" && origin != "1") throw UsageError("--tracks-origin must be 0 or 1");
        if (origin == "0")
            for (MotRow& r : *in.tracks) r.box.x += 1.0, r.box.y += 1.0;
    }
    if (auto im = a.get("--image")) {
        StillRegOptions so;
        so.frame_max_side = q.opt.shake_max_side;
        in.still.emplace(readStill(*im), so);
        if (in.still->stillKeypoints() < 20)
            throw InputError("still image '" + *im + "' has too few features to register to");
    }
}

// Cheap consistency checks before minutes of work, from the container's
// frame counts when it states them (checked again on the decoded frames).
void checkFrameCounts(const MetricsRequest& q, const MetricsFiles& in) {
    const int64_t n = containerFrames(q.video);
    if (q.original) {
        const int64_t no = containerFrames(*q.original);
        if (n > 0 && no > 0 && n != no)
            throw InputError("mismatched frame counts: '" + q.video + "' has " + std::to_string(n) +
                             " frames, its original '" + *q.original + "' " + std::to_string(no));
    }
    if (n > 0 && in.truth && int64_t(in.truth->truth.size()) != n)
        throw InputError("mismatched frame counts: the ground-truth path has " +
                         std::to_string(in.truth->truth.size()) + " frames, '" + q.video + "' " + std::to_string(n));
    if (n > 0 && in.gt) {
        for (const auto* rows : {&*in.gt, &*in.tracks})
            for (const MotRow& r : *rows)
                if (r.frame > n)
                    throw InputError(std::string(rows == &*in.gt ? "ground truth" : "tracks") + ": frame " +
                                     std::to_string(r.frame) + " is outside the sequence (1.." + std::to_string(n) +
                                     ")");
    }
}

MetricsResult measure(MetricsRequest& q, const MetricsFiles& in, bool shake) {
    MetricsResult res;
    MetricsOptions& opt = q.opt;
    MetricsInputs rin;
    rin.still = in.still ? &*in.still : nullptr;
    rin.truth = in.truth ? &*in.truth : nullptr;
    rin.shake = shake;
    if (q.original) {
        opt.label = "original";
        res.ref = analyseVideo(*q.original, VideoRole::Reference, rin, opt);
    }
    MetricsInputs vin = rin;
    vin.reference = res.ref ? &*res.ref : nullptr;
    vin.gt = in.gt ? &*in.gt : nullptr;
    vin.tracks = in.tracks ? &*in.tracks : nullptr;
    opt.label = "video";
    res.m = analyseVideo(q.video, res.ref ? VideoRole::Output : VideoRole::Standalone, vin, opt);
    // Whole false tracks (needs the tracks in the original's frames, as the GT).
    if (res.m.have_detection && !opt.tracks_in_output)
        res.false_tracks = countFalseTracks(*in.gt, *in.tracks, in.structure ? &*in.structure : nullptr,
                                            res.m.frames, opt.iou);
    if (in.truth) res.true_shake = residualShake(in.truth->truth, res.m.size, res.m.lowpass);
    return res;
}

void writeCsv(const std::string& path, const MetricsResult& res) {
    const VideoMetrics& m = res.m;
    const std::optional<VideoMetrics>& ref = res.ref;
    std::ofstream f(path);
    if (!f) throw InputError("cannot write per-frame CSV '" + path + "'");
    f << "frame,psnr_db,psnr_picture_db,picture_share,geometric_mask,original_psnr_db,cropping,distortion,"
         "shake_dev_x,shake_dev_y,det_gt,det_detections,det_tp,det_fp,det_fn\n";
    char buf[512];
    for (int k = 0; k < m.frames; ++k) {
        auto opt_num = [](bool ok, double v) { return ok && std::isfinite(v) ? fmtNum(v, "%.4f") : std::string(); };
        const bool pair = k + 1 < m.frames;
        const bool scored = m.have_shake && m.shake.per_frame[k].scored;
        std::string det = ",,,,";
        if (m.have_detection) {
            const FrameDetection& d = m.detection.per_frame[k];
            det = std::to_string(d.gt) + "," + std::to_string(d.detections) + "," + std::to_string(d.tp) + "," +
                  std::to_string(d.fp) + "," + std::to_string(d.fn);
        }
        std::snprintf(buf, sizeof buf, "%d,%s,%s,%.5f,%d,%s,%s,%s,%s,%s,%s\n", k + 1,
                      opt_num(pair, pair ? m.psnr[k] : 0).c_str(), opt_num(pair, pair ? m.psnr_picture[k] : 0).c_str(),
                      m.picture_share[k], int(m.geometric_mask[k]),
                      opt_num(ref && pair, ref && pair ? ref->psnr[k] : 0).c_str(),
                      opt_num(m.B[k].has_value(), m.B[k] ? croppingOf(*m.B[k]) : 0).c_str(),
                      opt_num(m.B[k].has_value(), m.B[k] ? distortionOf(*m.B[k]) : 0).c_str(),
                      opt_num(scored, scored ? m.shake.per_frame[k].centre_dev.x : 0).c_str(),
                      opt_num(scored, scored ? m.shake.per_frame[k].centre_dev.y : 0).c_str(), det.c_str());
        f << buf;
    }
    if (!f) throw InputError("cannot write per-frame CSV '" + path + "'");
}

void addMetricsJson(JsonObject& j, const std::string& p, const VideoMetrics& m) {
    j.add(p + "frames", m.frames);
    j.add(p + "itf_db", m.itf).add(p + "itf_picture_db", m.itf_picture);
    j.add(p + "picture_share_mean", m.share_mean).add(p + "picture_share_min", m.share_min);
    j.add(p + "geometric_mask_frames", m.geometric_frames);
    if (m.have_crop) {
        j.add(p + "cropping_ratio", m.crop.cropping).add(p + "cropping_min", m.crop.cropping_min);
        j.add(p + "distortion", m.crop.distortion).add(p + "distortion_mean", m.crop.distortion_mean);
        j.add(p + "b_failed", m.crop.failed);
    }
    j.add(p + "stability", m.stability.score).add(p + "stability_translation", m.stability.translation);
    j.add(p + "stability_rotation", m.stability.rotation).add(p + "stability_x", m.stability.x);
    j.add(p + "stability_y", m.stability.y).add(p + "stability_pairs_failed", m.stability.failed);
    if (m.have_shake) {
        j.add(p + "shake_mode", m.shake_mode).add(p + "shake_px", m.shake.rms);
        j.add(p + "shake_x_px", m.shake.rms_x).add(p + "shake_y_px", m.shake.rms_y);
        j.add(p + "shake_corner_rms_px", m.shake.corner_rms).add(p + "shake_scored", m.shake.scored);
        j.add(p + "shake_failed", m.shake.failed).add(p + "mean_scale", m.shake.mean_scale);
    }
    if (m.have_crop) j.add(p + "zoom", m.crop.zoom);
    if (m.have_motion) {
        j.add(p + "motion_static_camera", m.motion.static_camera ? 1 : 0);
        j.add(p + "drift_centre_px", m.motion.drift_centre).add(p + "drift_corners_px", m.motion.drift_corners);
        j.add(p + "drift_max_px", m.motion.drift_max);
        j.add(p + "deviation_centre_px", m.motion.deviation_centre);
        j.add(p + "deviation_corners_px", m.motion.deviation_corners);
    }
}

// Where the misses are (detection.hpp): the named bins of one breakdown.
std::string recallJson(const std::vector<RecallBin>& bins) {
    std::string s = "[";
    char buf[160];
    for (size_t i = 0; i < bins.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s{\"bin\": %s, \"objects\": %d, \"boxes\": %d, \"matched\": %d, \"dr\": %.6g}",
                      i ? ", " : "", JsonObject::quote(bins[i].name).c_str(), bins[i].objects, bins[i].boxes,
                      bins[i].matched, bins[i].dr);
        s += buf;
    }
    return s + "]";
}

void printRecall(FILE* human, const char* what, const std::vector<RecallBin>& bins) {
    if (bins.empty()) return;
    std::fprintf(human, "  DR by %s:", what);
    for (const RecallBin& b : bins)
        std::fprintf(human, " %s %.3f (%d object%s)", b.name.c_str(), b.dr, b.objects, b.objects == 1 ? "" : "s");
    std::fprintf(human, "\n");
}

void addDetectionJson(JsonObject& j, const MetricsResult& res, bool structure) {
    if (res.m.have_detection) {
        const DetectionSummary& d = res.m.detection;
        j.add("iou", d.iou).add("gt_objects", d.gt_objects).add("gt_boxes", d.gt_boxes);
        j.add("detections", d.detections).add("ignored_detections", d.ignored);
        j.add("tp", d.tp).add("fp", d.fp).add("fn", d.fn);
        j.add("dr", d.dr).add("far", d.far).add("fp_per_frame", d.fp_per_frame);
        j.add("mota", d.mota).add("motp_iou", d.motp).add("id_switches", d.switches);
        j.add("idf1", d.idf1).add("idp", d.idp).add("idr", d.idr);
        j.raw("dr_by_class", recallJson(recallByClass(d))).raw("dr_by_size", recallJson(recallBySize(d)));
        if (const auto sp = recallBySpeed(d); !sp.empty()) j.raw("dr_by_speed", recallJson(sp));
    }
    if (const auto& ft = res.false_tracks) {
        j.add("tracks", ft->tracks).add("false_tracks", ft->false_tracks);
        if (structure) j.add("false_tracks_structure", ft->false_on_structure);
        j.add("false_tracks_per_100_frames", ft->per_100_frames);
        if (structure) j.add("false_tracks_structure_per_100_frames", ft->structure_per_100_frames);
    }
}

void writeMetricsJson(const std::string& path, const MetricsRequest& q, const MetricsResult& res, bool structure) {
    const VideoMetrics& m = res.m;
    JsonObject j;
    j.add("video", q.video);
    if (res.ref) j.add("original", res.ref->path);
    j.add("width", m.size.width).add("height", m.size.height).add("fps", m.fps);
    j.add("luma", m.luma_native ? "Y plane as stored" : "converted to GRAY8 by swscale");
    addMetricsJson(j, "", m);
    if (res.ref) {
        addMetricsJson(j, "original_", *res.ref);
        j.add("itf_gain_db", m.itf - res.ref->itf).add("itf_picture_gain_db", m.itf_picture - res.ref->itf_picture);
    }
    if (res.true_shake) j.add("true_shake_px", res.true_shake->rms);
    addDetectionJson(j, res, structure);
    j.add("seconds", m.seconds + (res.ref ? res.ref->seconds : 0.0), 4);
    writeJson(j, path);
}

// ITF, real picture, and the Liu et al. measures.
void printPicture(FILE* human, const MetricsRequest& q, const MetricsResult& res) {
    const VideoMetrics& m = res.m;
    const std::optional<VideoMetrics>& ref = res.ref;
    std::fprintf(human, "aeroeval metrics: %s (%dx%d, %d frames, %.4g fps)%s%s\n", q.video.c_str(), m.size.width,
                 m.size.height, m.frames, m.fps, ref ? "; original: " : "", ref ? ref->path.c_str() : "");
    std::fprintf(human, "luma: %s\n",
                 m.luma_native ? "the decoded Y plane as stored (as ffmpeg's psnr filter sees it)"
                               : "converted to GRAY8 by swscale (the video is not 8-bit YUV)");
    std::fprintf(human, "ITF (mean PSNR of consecutive frames, eq. 20): %s dB", fmtNum(m.itf, "%.3f").c_str());
    if (ref)
        std::fprintf(human, "; original %s dB; gain %+.3f dB", fmtNum(ref->itf, "%.3f").c_str(), m.itf - ref->itf);
    std::fprintf(human, "\n");
    std::fprintf(human, "ITF over real picture in both frames: %s dB", fmtNum(m.itf_picture, "%.3f").c_str());
    if (ref)
        std::fprintf(human, "; original %s dB; gain %+.3f dB", fmtNum(ref->itf_picture, "%.3f").c_str(),
                     m.itf_picture - ref->itf_picture);
    std::fprintf(human, "\nreal picture per frame: mean %.1f%%, min %.1f%% (%s for %d of %d frames%s)\n",
                 100 * m.share_mean, 100 * m.share_min, ref ? "from B_t" : "from pixels",
                 ref ? m.geometric_frames : m.frames - m.geometric_frames, m.frames,
                 ref && m.geometric_frames < m.frames ? ", from pixels for the rest" : "");
    std::fprintf(human, "Liu et al. 2013 (SIFT %s keypoints, ratio 0.7, RANSAC 5 px, > 10 matches):\n",
                 q.opt.sift.max_features ? ("<= " + std::to_string(q.opt.sift.max_features)).c_str() : "all");
    if (m.have_crop)
        std::fprintf(human, "  cropping ratio %s (min %s), zoom %s; distortion sigma2/sigma1 worst %s, mean %s; B_t failed %d\n",
                     fmtNum(m.crop.cropping).c_str(), fmtNum(m.crop.cropping_min).c_str(),
                     fmtNum(m.crop.zoom, "%.4f").c_str(), fmtNum(m.crop.distortion, "%.4f").c_str(), fmtNum(m.crop.distortion_mean, "%.4f").c_str(),
                     m.crop.failed);
    else
        std::fprintf(human, "  cropping ratio, distortion: need --original\n");
    auto stab = [&](const StabilityScore& s) {
        return fmtNum(s.score) + " (translation " + fmtNum(s.translation) + ", rotation " + fmtNum(s.rotation) +
               "; x " + fmtNum(s.x) + ", y " + fmtNum(s.y) + "; failed pairs " + std::to_string(s.failed) + ")";
    };
    std::fprintf(human, "  stability score %s\n", stab(m.stability).c_str());
    if (ref) std::fprintf(human, "  original's      %s\n", stab(ref->stability).c_str());
}

void printShake(FILE* human, const MetricsResult& res) {
    const VideoMetrics& m = res.m;
    if (!m.have_shake) return;
    std::fprintf(human, "residual shake (%s, %s window %d): %.3f px (x %.3f, y %.3f), corner RMS %.3f px; "
                        "scored %d, unregistered %d; mean scale %.4f\n",
                 m.shake_mode.c_str(), lowPassName(m.lowpass.kind), m.lowpass.window, m.shake.rms, m.shake.rms_x,
                 m.shake.rms_y, m.shake.corner_rms, m.shake.scored, m.shake.failed, m.shake.mean_scale);
    if (res.ref && res.ref->have_shake)
        std::fprintf(human, "  original: %.3f px (x %.3f, y %.3f)\n", res.ref->shake.rms, res.ref->shake.rms_x,
                     res.ref->shake.rms_y);
    if (res.true_shake) std::fprintf(human, "  ground-truth path of the original: %.3f px\n", res.true_shake->rms);
    if (m.have_motion) {
        const OutputMotion& o = m.motion;
        std::fprintf(human, "output motion against the intended camera (%s camera): drift from the first frame "
                            "%.3f px centre, %.3f px corners (max %.3f); deviation %.3f px centre, %.3f px corners\n",
                     o.static_camera ? "static" : "moving", o.drift_centre, o.drift_corners, o.drift_max,
                     o.deviation_centre, o.deviation_corners);
    }
}

void printDetection(FILE* human, const MetricsResult& res, bool structure) {
    if (res.m.have_detection) {
        const DetectionSummary& d = res.m.detection;
        std::fprintf(human,
                     "detection (IoU >= %g, one-to-one per frame): GT objects %d, GT boxes %d, detections %d "
                     "(%d ignored: on consider-0 GT)\n  TP %d FP %d FN %d: DR %.4f, FAR %.4f (FP/(TP+FP)), "
                     "%.3f FP per frame\n  MOTA %.4f, MOTP %.4f (mean IoU), ID switches %d; IDF1 %.4f (IDP %.4f, "
                     "IDR %.4f)\n",
                     d.iou, d.gt_objects, d.gt_boxes, d.detections, d.ignored, d.tp, d.fp, d.fn, d.dr, d.far,
                     d.fp_per_frame, d.mota, d.motp, d.switches, d.idf1, d.idp, d.idr);
        printRecall(human, "class", recallByClass(d));
        printRecall(human, "size (larger side of the mean box)", recallBySize(d));
        printRecall(human, "speed over the ground", recallBySpeed(d));
    }
    if (const auto& ft = res.false_tracks) {
        std::fprintf(human, "false tracks (matching no GT box in more than half of their frames): %d of %d tracks, "
                            "%.2f per 100 frames",
                     ft->false_tracks, ft->tracks, ft->per_100_frames);
        if (structure)
            std::fprintf(human, "; on static structure %d (%.2f per 100 frames)", ft->false_on_structure,
                         ft->structure_per_100_frames);
        std::fprintf(human, "\n");
    }
}

}  // namespace

int runMetrics(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--original", "--image", "--gt-path", "--tracks", "--gt", "--structure", "--iou", "--sift-features", "--window", "--tracks-frame", "--tracks-origin",
                  "--csv", "--json", "--threads"},
                 {"--no-shake", "--progress", "--quiet"});
    MetricsRequest q = parseRequest(a);
    const bool json_stdout = q.json_path && *q.json_path == "-";
    FILE* human = json_stdout ? stderr : stdout;

    // Inputs first, so that a broken ground-truth file fails before minutes of work.
    MetricsFiles in;
    readFiles(a, q, in);
    checkFrameCounts(q, in);
    const MetricsResult res = measure(q, in, !a.flag("--no-shake"));
    if (auto c = a.get("--csv")) writeCsv(*c, res);
    const bool structure = in.structure.has_value();
    if (q.json_path) writeMetricsJson(*q.json_path, q, res, structure);
    if (a.flag("--quiet")) return 0;
    printPicture(human, q, res);
    printShake(human, res);
    printDetection(human, res, structure);
    std::fprintf(human, "time: %.1f s\n", res.m.seconds + (res.ref ? res.ref->seconds : 0.0));
    return 0;
}

}  // namespace aeroeval::cli
