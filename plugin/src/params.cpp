#include "params.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace aerostab::plugin {

namespace {

// Defaults and why: see README "Defaults and what they were measured on".
const aerostab_param_info kParams[] = {
    {"log", AEROSTAB_PARAM_STRING, "", 0, 0, nullptr, "analysis log path: written by pass 1, read by pass 2"},
    // Pass 1 (analysis)
    {"analysis_width", AEROSTAB_PARAM_INT, "480", 0, 8192, nullptr,
     "analyse frames downscaled to this width (0 = full size)"},
    {"tracking", AEROSTAB_PARAM_ENUM, "lk", 0, 0, "lk|match",
     "how consecutive frames are put in correspondence: lk = track points (pyramidal Lucas-Kanade), detecting "
     "and matching keypoints only where tracking loses the frame; match = detect and match keypoints in every "
     "frame (the paper: SIFT in every frame, several times slower)"},
    {"detector", AEROSTAB_PARAM_ENUM, "sift", 0, 0, "sift|orb", "feature detector (with tracking=lk: where tracking is lost)"},
    {"max_features", AEROSTAB_PARAM_INT, "1000", 16, 20000, nullptr, "keypoints kept per frame, spread over a grid"},
    {"grid", AEROSTAB_PARAM_INT, "8", 1, 64, nullptr, "grid cells across the frame for spreading keypoints"},
    {"contrast", AEROSTAB_PARAM_DOUBLE, "0.02", 0.001, 0.2, nullptr, "SIFT contrast threshold"},
    {"ratio", AEROSTAB_PARAM_DOUBLE, "0.8", 0.1, 1.0, nullptr, "Lowe ratio test: nearest/second-nearest below this"},
    {"match_radius", AEROSTAB_PARAM_DOUBLE, "0.1", 0.0, 1.0, nullptr,
     "guided matching: search radius (fraction of the analysis width) around where the last motion predicts each "
     "keypoint; 0 = compare every keypoint with every keypoint"},
    {"model", AEROSTAB_PARAM_ENUM, "auto", 0, 0, "auto|similarity|homography|translation",
     "global motion model: the camera path is the paper's similarity (or a translation); homography also registers "
     "the ground with a homography for moving-object detection (oblique views), auto does so in the frames where "
     "the similarity leaves structured residuals"},
    {"ransac_alpha", AEROSTAB_PARAM_DOUBLE, "0.95", 0.5, 0.9999, nullptr,
     "chi-square confidence of the RANSAC inlier test"},
    {"ransac_sigma", AEROSTAB_PARAM_DOUBLE, "1", 0.05, 20, nullptr,
     "keypoint position noise in analysis pixels (inlier threshold scale)"},
    {"ransac_p", AEROSTAB_PARAM_DOUBLE, "0.99", 0.5, 0.999999, nullptr,
     "probability of drawing one outlier-free sample (iteration count)"},
    {"ransac_max_iter", AEROSTAB_PARAM_INT, "1000", 1, 100000, nullptr, "RANSAC iteration cap"},
    {"min_inliers", AEROSTAB_PARAM_INT, "8", 2, 10000, nullptr, "fewer inliers flag the frame as failed"},
    {"max_shift", AEROSTAB_PARAM_DOUBLE, "0.25", 0.01, 1.0, nullptr,
     "a frame-to-frame shift beyond this fraction of the frame width or height is flagged 'large' and interpolated"},
    {"cut_similarity", AEROSTAB_PARAM_DOUBLE, "0.5", 0.0, 1.0, nullptr,
     "an unmatched textured frame whose thumbnail correlates below this with the previous one is a scene cut (0 = never)"},
    {"threads", AEROSTAB_PARAM_INT, "0", 0, 64, nullptr,
     "feature-detection threads in pass 1 (0 = one per core); results do not depend on it"},
    // Pass 2 (render)
    {"smoother", AEROSTAB_PARAM_ENUM, "gaussian", 0, 0, "gaussian|median|median+gaussian",
     "path smoother separating intended motion from shake"},
    {"smoothing", AEROSTAB_PARAM_INT, "15", 0, 1000, nullptr, "smoothing radius in frames (window 2r+1)"},
    {"border", AEROSTAB_PARAM_ENUM, "crop", 0, 0, "crop|black|replicate",
     "crop: zoom so no border shows; black/replicate: fill uncovered pixels"},
    {"zoom", AEROSTAB_PARAM_DOUBLE, "0", 0, 4, nullptr, "fixed zoom >= 1, or 0 = automatic (crop)"},
    {"max_zoom", AEROSTAB_PARAM_DOUBLE, "1.1", 1, 4, nullptr,
     "largest automatic zoom; corrections are limited to fit it"},
    {"zoom_reference", AEROSTAB_PARAM_INT, "6", 0, 1000, nullptr,
     "automatic zoom = what Gaussian smoothing of this radius needs (99th percentile); 0 = max_zoom"},
    {"interpolation", AEROSTAB_PARAM_ENUM, "bilinear", 0, 0, "bilinear|bicubic|nearest", "warp interpolation"},
    // Moving objects (core/include/aerostab/moving_objects.hpp, kalman_tracker.hpp).
    // Distances are analysis pixels, speeds analysis pixels per frame.
    {"detect", AEROSTAB_PARAM_ENUM, "integrated", 0, 0, "none|integrated|after",
     "moving objects: none = off; integrated = from pass 1's keypoints, kept out of the camera motion, tracks in the log; "
     "after = the same detector on pass 2's stabilized frames (paper 5.3.1 baseline)"},
    {"detect_rule", AEROSTAB_PARAM_ENUM, "robust", 0, 0, "robust|mean",
     "moving-keypoint threshold: robust = median + k*MAD of inlier residuals over 1..detect_window frames; "
     "mean = the paper's mean match residual of the frame"},
    {"detect_k", AEROSTAB_PARAM_DOUBLE, "4", 0.5, 50, nullptr, "robust rule: threshold = median + k * 1.4826 * MAD"},
    {"detect_min_residual", AEROSTAB_PARAM_DOUBLE, "0.8", 0, 20, nullptr,
     "robust rule: threshold floor, analysis pixels"},
    {"detect_window", AEROSTAB_PARAM_INT, "8", 1, 64, nullptr,
     "longest residual window in frames (slow movers accumulate evidence); 1 = single frame"},
    {"detect_min_samples", AEROSTAB_PARAM_INT, "12", 3, 10000, nullptr,
     "fewest inlier chains a window needs for its threshold (else it is not tested)"},
    {"detect_noise_size", AEROSTAB_PARAM_DOUBLE, "4", 0, 1000, nullptr,
     "keypoint size above which residual noise grows as sqrt(size/this); 0 = off"},
    {"detect_steadiness", AEROSTAB_PARAM_DOUBLE, "0.4", 0, 5, nullptr,
     "relative disagreement allowed between the halves of a window (mismatches jump)"},
    {"detect_max_speed", AEROSTAB_PARAM_DOUBLE, "16", 0.1, 10000, nullptr, "faster residual motion is a mismatch"},
    {"detect_min_points", AEROSTAB_PARAM_INT, "2", 1, 1000, nullptr, "moving keypoints a region needs"},
    {"detect_lone_score", AEROSTAB_PARAM_DOUBLE, "1.5", 1, 1000, nullptr,
     "a lone keypoint makes a region with residual/threshold >= this ..."},
    {"detect_lone_frames", AEROSTAB_PARAM_INT, "4", 1, 1000, nullptr,
     "... steady over >= this many frames, and confirmed by the frame difference"},
    {"detect_radius", AEROSTAB_PARAM_DOUBLE, "16", 1, 1000, nullptr, "clustering: farthest link between keypoints"},
    {"detect_size_factor", AEROSTAB_PARAM_DOUBLE, "1.5", 0, 100, nullptr,
     "clustering: link distance also <= 4 + this * mean keypoint size"},
    {"detect_velocity_tol", AEROSTAB_PARAM_DOUBLE, "0.2", 0, 100, nullptr,
     "clustering: velocity agreement floor, px/frame"},
    {"detect_velocity_ratio", AEROSTAB_PARAM_DOUBLE, "0.3", 0, 10, nullptr,
     "clustering: velocity agreement, fraction of the speed"},
    {"detect_merge_gap", AEROSTAB_PARAM_DOUBLE, "2", 0, 100, nullptr, "regions closer than this, moving alike, merge"},
    {"detect_min_box", AEROSTAB_PARAM_DOUBLE, "3", 1, 1000, nullptr, "smallest box side"},
    {"detect_keypoint_extent", AEROSTAB_PARAM_DOUBLE, "0.5", 0.05, 10, nullptr,
     "a keypoint covers a square of this times its size"},
    {"detect_refine", AEROSTAB_PARAM_BOOL, "1", 0, 0, nullptr,
     "refine the boxes of small regions with the motion-compensated frame difference"},
    {"detect_refine_max", AEROSTAB_PARAM_DOUBLE, "48", 1, 10000, nullptr, "regions up to this size are refined"},
    {"detect_diff_lag", AEROSTAB_PARAM_INT, "40", 1, 200, nullptr,
     "frame difference: longest lag in frames (frames kept: 2x this)"},
    {"detect_diff_k", AEROSTAB_PARAM_DOUBLE, "5", 0.5, 100, nullptr,
     "frame difference threshold: median + k * 1.4826 * MAD around the region"},
    {"detect_diff_min", AEROSTAB_PARAM_DOUBLE, "10", 0, 255, nullptr, "frame difference threshold floor, grey levels"},
    {"detect_diff_min_area", AEROSTAB_PARAM_INT, "3", 1, 100000, nullptr,
     "frame difference: smallest blob, analysis pixels^2"},
    {"detect_search", AEROSTAB_PARAM_BOOL, "1", 0, 0, nullptr,
     "search the frame difference around confirmed tracks that got no keypoint region"},
    {"detect_search_frames", AEROSTAB_PARAM_INT, "60", 0, 100000, nullptr,
     "... for at most this many frames without keypoint support"},
    {"detect_scan", AEROSTAB_PARAM_BOOL, "1", 0, 0, nullptr,
     "full-frame frame-difference scan for small movers without moving keypoints"},
    {"detect_scan_lag", AEROSTAB_PARAM_INT, "10", 1, 200, nullptr,
     "scan: D = min(|I_k - I_k-L|, |I_k - I_k-2L|), L frames (at most detect_diff_lag)"},
    {"detect_scan_edge", AEROSTAB_PARAM_DOUBLE, "0.35", 0, 100, nullptr,
     "scan: threshold grows by this times the gradient magnitude (registration error at edges)"},
    {"detect_parallax", AEROSTAB_PARAM_BOOL, "1", 0, 0, nullptr,
     "static-world test: where the scene shows parallax (a common epipole), only motion across the epipolar lines "
     "makes a keypoint moving (buildings, trees and poles move along them)"},
    {"detect_scan_parallax", AEROSTAB_PARAM_DOUBLE, "1", 0, 1000, nullptr,
     "scan: no blobs near static keypoints whose parallax over 2 x detect_scan_lag frames exceeds this (px)"},
    {"detect_fragment_gap", AEROSTAB_PARAM_DOUBLE, "1", 0, 100, nullptr,
     "regions moving closely alike merge across up to this x the larger one's side (fragments of a large object)"},
    {"detect_fragment_max", AEROSTAB_PARAM_DOUBLE, "48", 0, 10000, nullptr,
     "... and at most this many analysis px"},
    {"detect_exclude", AEROSTAB_PARAM_BOOL, "1", 0, 0, nullptr,
     "integrated: keep moving keypoints and remembered object regions out of the camera motion"},
    {"detect_memory_margin", AEROSTAB_PARAM_DOUBLE, "3", 0, 1000, nullptr,
     "remembered object regions are grown by this"},
    {"detect_background_share", AEROSTAB_PARAM_DOUBLE, "0.3", 0, 1, nullptr,
     "nothing is kept out when fewer than this share of the matches would remain"},
    {"detect_registration", AEROSTAB_PARAM_ENUM, "identity", 0, 0, "identity|similarity",
     "after: stabilized frames taken as registered (the paper's baseline) or registered again"},
    {"track_confirm", AEROSTAB_PARAM_INT, "3", 1, 1000, nullptr, "hits that confirm a track"},
    {"track_confirm_scan", AEROSTAB_PARAM_INT, "8", 1, 1000, nullptr,
     "hits that confirm a track started by the scan (no keypoints)"},
    {"track_fragment_gap", AEROSTAB_PARAM_DOUBLE, "0.5", 0, 100, nullptr,
     "tracks moving closely alike within this x the larger box's side are one object"},
    {"track_tentative_misses", AEROSTAB_PARAM_INT, "2", 0, 1000, nullptr,
     "a tentative track missing more frames in a row is dropped"},
    {"track_max_misses", AEROSTAB_PARAM_INT, "15", 0, 100000, nullptr,
     "a confirmed track coasting more frames in a row ends"},
    {"track_gate", AEROSTAB_PARAM_DOUBLE, "13.8", 0.1, 1000, nullptr,
     "association gate, squared Mahalanobis distance of the centre (chi-square 2 dof)"},
    {"track_gate_px", AEROSTAB_PARAM_DOUBLE, "4", 0, 1000, nullptr, "detections this close are never gated out"},
    {"track_accel", AEROSTAB_PARAM_DOUBLE, "0.1", 0.001, 100, nullptr, "Kalman process noise, px/frame^2"},
    {"track_meas_sigma", AEROSTAB_PARAM_DOUBLE, "1", 0.01, 100, nullptr, "Kalman box-centre measurement noise, px"},
    {"track_size_sigma", AEROSTAB_PARAM_DOUBLE, "0.5", 0.001, 100, nullptr, "Kalman box-size random walk, px/frame"},
    {"track_velocity_sigma", AEROSTAB_PARAM_DOUBLE, "0.3", 0.001, 100, nullptr,
     "noise of a region's keypoint velocity, px/frame"},
    {"track_min_travel", AEROSTAB_PARAM_DOUBLE, "3", 0, 100000, nullptr,
     "tracks moving less over the ground are stationary (parked) and not reported"},
    {"track_area_ratio", AEROSTAB_PARAM_DOUBLE, "4", 1, 1000, nullptr,
     "a track and a detection whose box areas differ more never pair"},
    {"track_stitch_gap", AEROSTAB_PARAM_INT, "60", 0, 100000, nullptr,
     "offline: a track starting at most this many frames after another ended where it was heading continues it"},
    {"track_stitch_radius", AEROSTAB_PARAM_DOUBLE, "6", 0, 100000, nullptr, "... within this (+0.2 px per gap frame)"},
    {"track_backfill", AEROSTAB_PARAM_INT, "30", 0, 100000, nullptr,
     "offline: a track is extended back over the ground this many frames at most (detection lags an object's appearance)"},
    {"draw_tracks", AEROSTAB_PARAM_BOOL, "0", 0, 0, nullptr, "pass 2: draw the tracks (red boxes and ids) on the output"},
};
constexpr int kParamCount = sizeof kParams / sizeof kParams[0];

bool parse_double(const std::string& s, double& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
}

bool parse_int(const std::string& s, long long& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string range_text(const aerostab_param_info& p) {
    char b[96];
    std::snprintf(b, sizeof b, "%g..%g", p.min_value, p.max_value);
    return b;
}

}  // namespace

const aerostab_param_info* param_table(int* count) {
    if (count) *count = kParamCount;
    return kParams;
}

const aerostab_param_info* find_param(const std::string& name) {
    for (const auto& p : kParams)
        if (name == p.name) return &p;
    return nullptr;
}

std::string set_value(std::map<std::string, std::string>& values, const std::string& name, const std::string& value) {
    const aerostab_param_info* p = find_param(name);
    if (!p) return "unknown parameter '" + name + "'";
    std::string canonical = value;
    switch (p->type) {
        case AEROSTAB_PARAM_INT: {
            long long v;
            if (!parse_int(value, v)) return "parameter " + name + " needs an integer, got '" + value + "'";
            if (v < p->min_value || v > p->max_value)
                return "parameter " + name + "=" + value + " is out of range " + range_text(*p);
            break;
        }
        case AEROSTAB_PARAM_DOUBLE: {
            double v;
            if (!parse_double(value, v)) return "parameter " + name + " needs a number, got '" + value + "'";
            if (v < p->min_value || v > p->max_value)
                return "parameter " + name + "=" + value + " is out of range " + range_text(*p);
            if (name == "zoom" && v > 0.0 && v < 1.0) return "parameter zoom must be 0 (automatic) or >= 1";
            break;
        }
        case AEROSTAB_PARAM_BOOL:
            if (value == "1" || value == "true" || value == "yes" || value == "y") canonical = "1";
            else if (value == "0" || value == "false" || value == "no" || value == "n") canonical = "0";
            else return "parameter " + name + " needs 0/1, got '" + value + "'";
            break;
        case AEROSTAB_PARAM_ENUM: {
            const std::string choices = p->choices;
            size_t i = 0;
            bool found = false;
            while (i <= choices.size() && !found) {
                size_t j = choices.find('|', i);
                if (j == std::string::npos) j = choices.size();
                found = choices.compare(i, j - i, value) == 0 && !value.empty();
                i = j + 1;
            }
            if (!found) return "parameter " + name + " must be one of " + choices + ", got '" + value + "'";
            break;
        }
        case AEROSTAB_PARAM_STRING:
            if (value.find('\n') != std::string::npos) return "parameter " + name + " must be one line";
            break;
    }
    values[name] = canonical;
    return "";
}

std::map<std::string, std::string> default_values() {
    std::map<std::string, std::string> v;
    for (const auto& p : kParams) v[p.name] = p.default_value;
    return v;
}

namespace {
// Values were validated by set_value (or are defaults); from_chars is locale-independent.
double num(const std::map<std::string, std::string>& v, const char* k) {
    double d = 0.0;
    parse_double(v.at(k), d);
    return d;
}
int integer(const std::map<std::string, std::string>& v, const char* k) {
    long long i = 0;
    parse_int(v.at(k), i);
    return static_cast<int>(i);
}
}  // namespace

AnalysisParams analysis_params(const std::map<std::string, std::string>& v) {
    AnalysisParams a;
    a.analysis_width = integer(v, "analysis_width");
    a.tracking = v.at("tracking");
    a.detector = v.at("detector");
    a.detector_params.max_features = integer(v, "max_features");
    a.detector_params.grid_cols = integer(v, "grid");
    a.detector_params.contrast_threshold = num(v, "contrast");
    a.ratio = num(v, "ratio");
    a.match_radius = num(v, "match_radius");
    a.model = v.at("model");
    a.ransac.alpha = num(v, "ransac_alpha");
    a.ransac.sigma = num(v, "ransac_sigma");
    a.ransac.confidence = num(v, "ransac_p");
    a.ransac.max_iterations = integer(v, "ransac_max_iter");
    a.ransac.min_inliers = integer(v, "min_inliers");
    a.max_shift = num(v, "max_shift");
    a.cut_similarity = num(v, "cut_similarity");
    a.threads = integer(v, "threads");
    a.detect_objects = v.at("detect") == "integrated";
    a.objects = object_params(v);
    return a;
}

RenderParams render_params(const std::map<std::string, std::string>& v) {
    RenderParams r;
    r.smoother = v.at("smoother");
    r.smoothing = integer(v, "smoothing");
    r.border = v.at("border");
    r.zoom = num(v, "zoom");
    r.max_zoom = num(v, "max_zoom");
    r.zoom_reference = integer(v, "zoom_reference");
    return r;
}

MovingObjectParams object_params(const std::map<std::string, std::string>& v) {
    MovingObjectParams o;
    o.rule = v.at("detect_rule");
    o.robust_k = num(v, "detect_k");
    o.min_residual = num(v, "detect_min_residual");
    o.chain_frames = integer(v, "detect_window");
    o.min_stat_samples = integer(v, "detect_min_samples");
    o.noise_size_ref = num(v, "detect_noise_size");
    o.consistency_ratio = num(v, "detect_steadiness");
    o.max_speed = num(v, "detect_max_speed");
    o.min_points = integer(v, "detect_min_points");
    o.single_point_score = num(v, "detect_lone_score");
    o.single_point_frames = integer(v, "detect_lone_frames");
    o.cluster.radius = num(v, "detect_radius");
    o.cluster.size_factor = num(v, "detect_size_factor");
    o.cluster.velocity_tolerance = num(v, "detect_velocity_tol");
    o.cluster.velocity_ratio = num(v, "detect_velocity_ratio");
    o.merge_gap = num(v, "detect_merge_gap");
    o.min_box = num(v, "detect_min_box");
    o.keypoint_extent = num(v, "detect_keypoint_extent");
    o.refine = v.at("detect_refine") == "1";
    o.refine_max_size = num(v, "detect_refine_max");
    o.diff_max_lag = integer(v, "detect_diff_lag");
    o.diff_k = num(v, "detect_diff_k");
    o.diff_min_level = num(v, "detect_diff_min");
    o.diff_min_area = integer(v, "detect_diff_min_area");
    o.track_search = v.at("detect_search") == "1";
    o.search_frames = integer(v, "detect_search_frames");
    o.scan = v.at("detect_scan") == "1";
    o.scan_lag = integer(v, "detect_scan_lag");
    o.scan_edge = num(v, "detect_scan_edge");
    o.parallax = v.at("detect_parallax") == "1";
    o.scan_parallax = num(v, "detect_scan_parallax");
    o.fragment_gap_ratio = num(v, "detect_fragment_gap");
    o.fragment_gap_max = num(v, "detect_fragment_max");
    o.tracker.confirm_hits_scan = integer(v, "track_confirm_scan");
    o.tracker.fragment_gap_ratio = num(v, "track_fragment_gap");
    o.exclude_moving = v.at("detect_exclude") == "1";
    o.memory_margin = num(v, "detect_memory_margin");
    o.min_background_share = num(v, "detect_background_share");
    o.tracker.confirm_hits = integer(v, "track_confirm");
    o.tracker.tentative_max_misses = integer(v, "track_tentative_misses");
    o.tracker.max_misses = integer(v, "track_max_misses");
    o.tracker.gate_chi2 = num(v, "track_gate");
    o.tracker.gate_min_px = num(v, "track_gate_px");
    o.tracker.accel = num(v, "track_accel");
    o.tracker.meas_sigma = num(v, "track_meas_sigma");
    o.tracker.size_sigma = num(v, "track_size_sigma");
    o.tracker.velocity_sigma = num(v, "track_velocity_sigma");
    o.tracker.min_travel = num(v, "track_min_travel");
    o.tracker.max_area_ratio = num(v, "track_area_ratio");
    o.tracker.stitch_gap = integer(v, "track_stitch_gap");
    o.tracker.stitch_radius = num(v, "track_stitch_radius");
    o.tracker.backfill = integer(v, "track_backfill");
    return o;
}

int interpolation(const std::map<std::string, std::string>& v) {
    const std::string& s = v.at("interpolation");
    if (s == "bicubic") return cv::INTER_CUBIC;
    if (s == "nearest") return cv::INTER_NEAREST;
    return cv::INTER_LINEAR;
}

}  // namespace aerostab::plugin
