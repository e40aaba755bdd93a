#include "param_registry.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace aerostab::plugin {

namespace {

using IntRef = int& (*)(Settings&);
using DoubleRef = double& (*)(Settings&);
using BoolRef = bool& (*)(Settings&);
using TextRef = std::string& (*)(Settings&);

// Groups: pass 1's settings are those of the first four; a log records them.
constexpr const char* kAnalysis = "analysis";
constexpr const char* kMotion = "motion";
constexpr const char* kObjects = "objects";
constexpr const char* kTracks = "tracks";
constexpr const char* kRender = "render";
constexpr const char* kOutput = "output";

struct Entry {
    aerostab_param_info info{};  // default_value is filled from Settings{} (see table())
    const char* group = kAnalysis;
    bool common = false;  // one of the few most people touch (--list-params shows these)
    IntRef i = nullptr;
    DoubleRef d = nullptr;
    BoolRef b = nullptr;
    TextRef t = nullptr;  // ENUM and STRING
};

Entry entry(const char* name, aerostab_param_type type, const char* group, double lo, double hi, const char* choices,
            const char* help) {
    Entry e;
    e.info = {name, type, nullptr, lo, hi, choices, help};
    e.group = group;
    return e;
}
Entry I(const char* name, const char* group, IntRef r, double lo, double hi, const char* help) {
    Entry e = entry(name, AEROSTAB_PARAM_INT, group, lo, hi, nullptr, help);
    e.i = r;
    return e;
}
Entry D(const char* name, const char* group, DoubleRef r, double lo, double hi, const char* help) {
    Entry e = entry(name, AEROSTAB_PARAM_DOUBLE, group, lo, hi, nullptr, help);
    e.d = r;
    return e;
}
Entry B(const char* name, const char* group, BoolRef r, const char* help) {
    Entry e = entry(name, AEROSTAB_PARAM_BOOL, group, 0, 0, nullptr, help);
    e.b = r;
    return e;
}
Entry E(const char* name, const char* group, TextRef r, const char* choices, const char* help) {
    Entry e = entry(name, AEROSTAB_PARAM_ENUM, group, 0, 0, choices, help);
    e.t = r;
    return e;
}
Entry S(const char* name, const char* group, TextRef r, const char* help) {
    Entry e = entry(name, AEROSTAB_PARAM_STRING, group, 0, 0, nullptr, help);
    e.t = r;
    return e;
}
Entry common(Entry e) {
    e.common = true;
    return e;
}

// The member a parameter sets, as a function pointer (a non-capturing lambda).
#define AT(T, member) [](Settings& s) -> T& { return s.member; }

// Defaults: the members' initial values; why each is what it is: README
// "Defaults and what they were measured on". Distances of the moving-object
// settings are analysis pixels, speeds analysis pixels per frame.

// The log path and pass 1: correspondences and the camera motion.
std::vector<Entry> analysis_entries() {
    return {
        common(S("log", kOutput, AT(std::string, log), "analysis log path: written by pass 1, read by pass 2")),
        S("path_csv", kOutput, AT(std::string, path_csv),
          "pass 2 writes the camera path here as CSV: measured, intended, crop room per axis (aeroeval plot-path)"),
        common(I("analysis_width", kAnalysis, AT(int, analysis.analysis_width), 0, 8192,
                 "analyse frames downscaled to this width (0 = full size)")),
        E("tracking", kAnalysis, AT(std::string, analysis.tracking), "lk|match",
          "how consecutive frames are put in correspondence: lk = track points (pyramidal Lucas-Kanade), detecting "
          "and matching keypoints only where tracking loses the frame; match = detect and match keypoints in every "
          "frame (the paper: SIFT in every frame, several times slower)"),
        E("detector", kAnalysis, AT(std::string, analysis.detector), "sift|orb",
          "feature detector (with tracking=lk: where tracking is lost)"),
        I("max_features", kAnalysis, AT(int, analysis.detector_params.max_features), 16, 20000,
          "keypoints kept per frame, spread over a grid"),
        I("grid", kAnalysis, AT(int, analysis.detector_params.grid_cols), 1, 64,
          "grid cells across the frame for spreading keypoints"),
        D("contrast", kAnalysis, AT(double, analysis.detector_params.contrast_threshold), 0.001, 0.2,
          "SIFT contrast threshold"),
        D("ratio", kAnalysis, AT(double, analysis.ratio), 0.1, 1.0, "Lowe ratio test: nearest/second-nearest below this"),
        D("match_radius", kAnalysis, AT(double, analysis.match_radius), 0.0, 1.0,
          "guided matching: search radius (fraction of the analysis width) around where the last motion predicts each "
          "keypoint; 0 = compare every keypoint with every keypoint"),
        common(I("threads", kAnalysis, AT(int, analysis.threads), 0, 64,
                 "pass 1's worker threads for the grey copies and features (0 = one per core), beside its one estimator "
                 "thread; results do not depend on it")),
        E("model", kMotion, AT(std::string, analysis.model), "auto|similarity|homography|translation",
          "global motion model: the camera path is the paper's similarity (or a translation); homography also "
          "registers the ground with a homography for moving-object detection (oblique views), auto does so in the "
          "frames where the similarity leaves structured residuals"),
        D("ransac_alpha", kMotion, AT(double, analysis.ransac.alpha), 0.5, 0.9999,
          "chi-square confidence of the RANSAC inlier test"),
        D("ransac_sigma", kMotion, AT(double, analysis.ransac.sigma), 0.05, 20,
          "keypoint position noise in analysis pixels (inlier threshold scale)"),
        D("ransac_p", kMotion, AT(double, analysis.ransac.confidence), 0.5, 0.999999,
          "probability of drawing one outlier-free sample (iteration count)"),
        I("ransac_max_iter", kMotion, AT(int, analysis.ransac.max_iterations), 1, 100000, "RANSAC iteration cap"),
        I("min_inliers", kMotion, AT(int, analysis.ransac.min_inliers), 2, 10000, "fewer inliers flag the frame as failed"),
        D("max_shift", kMotion, AT(double, analysis.max_shift), 0.01, 1.0,
          "a frame-to-frame shift beyond this fraction of the frame width or height is flagged 'large' and "
          "interpolated"),
        D("cut_similarity", kMotion, AT(double, analysis.cut_similarity), 0.0, 1.0,
          "an unmatched textured frame whose thumbnail correlates below this with the previous one is a scene cut "
          "(0 = never)"),
    };
}

// Moving objects (core/include/aerostab/moving_objects.hpp).
std::vector<Entry> object_entries() {
    return {
        common(E("detect", kObjects, AT(std::string, detect), "none|integrated|after",
                 "moving objects: none = off; integrated = from pass 1's keypoints, kept out of the camera motion, "
                 "tracks in the log; after = the same detector on pass 2's stabilized frames (paper 5.3.1 baseline)")),
        E("detect_rule", kObjects, AT(std::string, analysis.objects.rule), "robust|mean",
          "moving-keypoint threshold: robust = median + k*MAD of inlier residuals over 1..detect_window frames; "
          "mean = the paper's mean match residual of the frame"),
        D("detect_k", kObjects, AT(double, analysis.objects.robust_k), 0.5, 50,
          "robust rule: threshold = median + k * 1.4826 * MAD"),
        D("detect_min_residual", kObjects, AT(double, analysis.objects.min_residual), 0, 20,
          "robust rule: threshold floor, analysis pixels"),
        I("detect_window", kObjects, AT(int, analysis.objects.chain_frames), 1, 64,
          "longest residual window in frames (slow movers accumulate evidence); 1 = single frame"),
        I("detect_min_samples", kObjects, AT(int, analysis.objects.min_stat_samples), 3, 10000,
          "fewest inlier chains a window needs for its threshold (else it is not tested)"),
        D("detect_noise_size", kObjects, AT(double, analysis.objects.noise_size_ref), 0, 1000,
          "keypoint size above which residual noise grows as sqrt(size/this); 0 = off"),
        D("detect_steadiness", kObjects, AT(double, analysis.objects.consistency_ratio), 0, 5,
          "relative disagreement allowed between the halves of a window (mismatches jump)"),
        D("detect_max_speed", kObjects, AT(double, analysis.objects.max_speed), 0.1, 10000,
          "faster residual motion is a mismatch"),
        I("detect_min_points", kObjects, AT(int, analysis.objects.min_points), 1, 1000, "moving keypoints a region needs"),
        D("detect_lone_score", kObjects, AT(double, analysis.objects.single_point_score), 1, 1000,
          "a lone keypoint makes a region with residual/threshold >= this ..."),
        I("detect_lone_frames", kObjects, AT(int, analysis.objects.single_point_frames), 1, 1000,
          "... steady over >= this many frames, and confirmed by the frame difference"),
        D("detect_radius", kObjects, AT(double, analysis.objects.cluster.radius), 1, 1000,
          "clustering: farthest link between keypoints"),
        D("detect_size_factor", kObjects, AT(double, analysis.objects.cluster.size_factor), 0, 100,
          "clustering: link distance also <= 4 + this * mean keypoint size"),
        D("detect_velocity_tol", kObjects, AT(double, analysis.objects.cluster.velocity_tolerance), 0, 100,
          "clustering: velocity agreement floor, px/frame"),
        D("detect_velocity_ratio", kObjects, AT(double, analysis.objects.cluster.velocity_ratio), 0, 10,
          "clustering: velocity agreement, fraction of the speed"),
        D("detect_merge_gap", kObjects, AT(double, analysis.objects.merge_gap), 0, 100,
          "regions closer than this, moving alike, merge"),
        D("detect_min_box", kObjects, AT(double, analysis.objects.min_box), 1, 1000, "smallest box side"),
        D("detect_keypoint_extent", kObjects, AT(double, analysis.objects.keypoint_extent), 0.05, 10,
          "a keypoint covers a square of this times its size"),
        B("detect_refine", kObjects, AT(bool, analysis.objects.refine),
          "refine the boxes of small regions with the motion-compensated frame difference"),
        D("detect_refine_max", kObjects, AT(double, analysis.objects.refine_max_size), 1, 10000,
          "regions up to this size are refined"),
        I("detect_diff_lag", kObjects, AT(int, analysis.objects.diff_max_lag), 1, 200,
          "frame difference: longest lag in frames (frames kept: 2x this)"),
        D("detect_diff_k", kObjects, AT(double, analysis.objects.diff_k), 0.5, 100,
          "frame difference threshold: median + k * 1.4826 * MAD around the region"),
        D("detect_diff_min", kObjects, AT(double, analysis.objects.diff_min_level), 0, 255,
          "frame difference threshold floor, grey levels"),
        I("detect_diff_min_area", kObjects, AT(int, analysis.objects.diff_min_area), 1, 100000,
          "frame difference: smallest blob, analysis pixels^2"),
        B("detect_search", kObjects, AT(bool, analysis.objects.track_search),
          "search the frame difference around confirmed tracks that got no keypoint region"),
        I("detect_search_frames", kObjects, AT(int, analysis.objects.search_frames), 0, 100000,
          "... for at most this many frames without keypoint support (at most 10 in a frame that shows parallax)"),
        B("detect_scan", kObjects, AT(bool, analysis.objects.scan),
          "full-frame frame-difference scan for small movers without moving keypoints"),
        I("detect_scan_lag", kObjects, AT(int, analysis.objects.scan_lag), 1, 200,
          "scan: D = min(|I_k - I_k-L|, |I_k - I_k-2L|), L frames (at most detect_diff_lag)"),
        D("detect_scan_edge", kObjects, AT(double, analysis.objects.scan_edge), 0, 100,
          "scan: threshold grows by this times the gradient magnitude (registration error at edges)"),
        B("detect_parallax", kObjects, AT(bool, analysis.objects.parallax),
          "static-world test: where the scene shows parallax (a common epipole), only motion across the epipolar "
          "lines makes a keypoint moving (buildings, trees and poles move along them)"),
        D("detect_fragment_gap", kObjects, AT(double, analysis.objects.fragment_gap_ratio), 0, 100,
          "regions moving closely alike merge across up to this x the larger one's side (fragments of a large "
          "object)"),
        D("detect_fragment_max", kObjects, AT(double, analysis.objects.fragment_gap_max), 0, 10000,
          "... and at most this many analysis px"),
        B("detect_exclude", kObjects, AT(bool, analysis.objects.exclude_moving),
          "integrated: keep moving keypoints and remembered object regions out of the camera motion"),
        D("detect_memory_margin", kObjects, AT(double, analysis.objects.memory_margin), 0, 1000,
          "remembered object regions are grown by this"),
        D("detect_background_share", kObjects, AT(double, analysis.objects.min_background_share), 0, 1,
          "nothing is kept out when fewer than this share of the matches would remain"),
        E("detect_registration", kObjects, AT(std::string, detect_registration), "identity|similarity",
          "after: stabilized frames taken as registered (the paper's baseline) or registered again"),
    };
}

// Tracks (core/include/aerostab/kalman_tracker.hpp).
std::vector<Entry> track_entries() {
    return {
        I("track_confirm", kTracks, AT(int, analysis.objects.tracker.confirm_hits), 1, 1000, "hits that confirm a track"),
        I("track_confirm_scan", kTracks, AT(int, analysis.objects.tracker.confirm_hits_scan), 1, 1000,
          "hits that confirm a track started by the scan (no keypoints)"),
        D("track_fragment_gap", kTracks, AT(double, analysis.objects.tracker.fragment_gap_ratio), 0, 100,
          "tracks moving closely alike within this x the larger box's side are one object"),
        I("track_tentative_misses", kTracks, AT(int, analysis.objects.tracker.tentative_max_misses), 0, 1000,
          "a tentative track missing more frames in a row is dropped"),
        I("track_max_misses", kTracks, AT(int, analysis.objects.tracker.max_misses), 0, 100000,
          "a confirmed track coasting more frames in a row ends"),
        D("track_gate", kTracks, AT(double, analysis.objects.tracker.gate_chi2), 0.1, 1000,
          "association gate, squared Mahalanobis distance of the centre (chi-square 2 dof)"),
        D("track_gate_px", kTracks, AT(double, analysis.objects.tracker.gate_min_px), 0, 1000,
          "detections this close are never gated out"),
        D("track_accel", kTracks, AT(double, analysis.objects.tracker.accel), 0.001, 100,
          "Kalman process noise, px/frame^2"),
        D("track_meas_sigma", kTracks, AT(double, analysis.objects.tracker.meas_sigma), 0.01, 100,
          "Kalman box-centre measurement noise, px"),
        D("track_size_sigma", kTracks, AT(double, analysis.objects.tracker.size_sigma), 0.001, 100,
          "Kalman box-size random walk, px/frame"),
        D("track_velocity_sigma", kTracks, AT(double, analysis.objects.tracker.velocity_sigma), 0.001, 100,
          "noise of a region's keypoint velocity, px/frame"),
        D("track_min_travel", kTracks, AT(double, analysis.objects.tracker.min_travel), 0, 100000,
          "tracks moving less over the ground are stationary (parked) and not reported"),
        D("track_area_ratio", kTracks, AT(double, analysis.objects.tracker.max_area_ratio), 1, 1000,
          "a track and a detection whose box areas differ more never pair"),
        I("track_stitch_gap", kTracks, AT(int, analysis.objects.tracker.stitch_gap), 0, 100000,
          "offline: a track starting at most this many frames after another ended where it was heading continues it"),
        D("track_stitch_radius", kTracks, AT(double, analysis.objects.tracker.stitch_radius), 0, 100000,
          "... within this (+0.2 px per gap frame)"),
        I("track_min_frames", kTracks, AT(int, analysis.objects.tracker.min_report_frames), 0, 100000,
          "offline: tracks measured in fewer frames are not reported (evidence over time; 0 = off)"),
        I("track_backfill", kTracks, AT(int, analysis.objects.tracker.backfill), 0, 100000,
          "offline: a track is extended back over the ground this many frames at most (detection lags an object's "
          "appearance)"),
    };
}

// Pass 2 (render) and the output.
std::vector<Entry> render_entries() {
    return {
        common(E("smoother", kRender, AT(std::string, render.smoother), "l1|gaussian|median|median+gaussian",
                 "camera path: l1 = the smoothest path inside the crop (Grundmann et al., an LP), its joints rounded "
                 "by a Gaussian of radius `smoothing`; the others low-pass the path and are then limited to the crop")),
        common(D("smoothness", kRender, AT(double, render.smoothness), 0, 100,
                 "how much crop the path may spend: 50 = the zoom vid.stab's optzoom would pick, 100 = twice its "
                 "margin, 0 = no stabilization; the rounding radius scales with it")),
        common(E("lock", kRender, AT(std::string, render.lock), "auto|on|off",
                 "l1: hold the view still where the camera means to stay put (auto: spans of about zero intended "
                 "motion, such as a hover; on: everywhere the crop allows)")),
        I("smoothing", kRender, AT(int, render.smoothing), 0, 1000,
          "radius in frames: of the low-pass smoothers (window 2r+1); with l1 of the Gaussian that rounds its joints"),
        common(E("border", kRender, AT(std::string, render.border), "crop|black|replicate|fill",
                 "crop: zoom so no border shows; black/replicate: paint uncovered pixels; fill: from neighbouring "
                 "frames")),
        I("fill_window", kRender, AT(int, fill.window), 0, 60,
          "border=fill: frames before and after a frame that may fill its border (the output lags this much)"),
        E("fill_fallback", kRender, AT(std::string, fill.fallback), "extrapolate|replicate|black",
          "border=fill: what no frame of the window covers"),
        I("fill_feather", kRender, AT(int, fill.feather), 1, 256, "border=fill: width of the soft seams, pixels"),
        common(D("zoom", kRender, AT(double, render.zoom), 0, 4, "fixed zoom >= 1 (with border=crop: the mean view zoom), or 0 = automatic (crop)")),
        D("max_zoom", kRender, AT(double, render.max_zoom), 1, 4,
          "largest automatic zoom; corrections are limited to fit it"),
        I("zoom_reference", kRender, AT(int, render.zoom_reference), 0, 1000,
          "automatic zoom: vid.stab's rule (hide the translation of 98% of the corrections) for a Gaussian path of "
          "this radius; 0 = max_zoom"),
        D("limit_shift", kRender, AT(double, render.max_shift), 0, 10000,
          "l1: largest shift (px) the path may add to the camera's own, per axis; 0 = only the crop limits it"),
        D("limit_angle", kRender, AT(double, render.max_angle), 0, 180,
          "l1: largest rotation (degrees) the path may add to the camera's own; 0 = only the crop limits it"),
        E("interpolation", kRender, AT(std::string, interpolation), "bilinear|bicubic|nearest", "warp interpolation"),
        common(B("draw_tracks", kOutput, AT(bool, draw_tracks),
                 "pass 2: draw the tracks (red boxes and ids) on the output")),
    };
}

std::vector<Entry> entries() {
    std::vector<Entry> all;
    for (auto part : {analysis_entries, object_entries, track_entries, render_entries}) {
        std::vector<Entry> e = part();
        all.insert(all.end(), e.begin(), e.end());
    }
    return all;
}
#undef AT

// Shortest text that reads back to the same double (locale-independent).
std::string number_text(double v) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
}

std::string value_text(const Entry& e, const Settings& s) {
    Settings& m = const_cast<Settings&>(s);  // the accessors only read here
    if (e.i) return std::to_string(e.i(m));
    if (e.d) return number_text(e.d(m));
    if (e.b) return e.b(m) ? "1" : "0";
    return e.t(m);
}

struct Table {
    std::vector<Entry> rows;
    std::vector<std::string> defaults;  // owns the text of rows[i].info.default_value
};

const Table& table() {
    static const Table t = [] {
        Table t;
        t.rows = entries();
        const Settings defaults;
        for (const Entry& e : t.rows) t.defaults.push_back(value_text(e, defaults));
        for (size_t i = 0; i < t.rows.size(); ++i) t.rows[i].info.default_value = t.defaults[i].c_str();
        return t;
    }();
    return t;
}

const Entry* find(const std::string& name) {
    for (const Entry& e : table().rows)
        if (name == e.info.name) return &e;
    return nullptr;
}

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

bool is_choice(const char* choices, const std::string& value) {
    const std::string c = choices;
    for (size_t i = 0; i <= c.size();) {
        size_t j = c.find('|', i);
        if (j == std::string::npos) j = c.size();
        if (!value.empty() && c.compare(i, j - i, value) == 0) return true;
        i = j + 1;
    }
    return false;
}

}  // namespace

AnalysisParams Settings::analysis_params() const {
    AnalysisParams a = analysis;
    a.detect_objects = detect == "integrated";
    return a;
}

int Settings::interpolation_flag() const {
    if (interpolation == "bicubic") return cv::INTER_CUBIC;
    if (interpolation == "nearest") return cv::INTER_NEAREST;
    return cv::INTER_LINEAR;
}

int param_count() { return static_cast<int>(table().rows.size()); }

const aerostab_param_info* param_info(int index) {
    if (index < 0 || index >= param_count()) return nullptr;
    return &table().rows[static_cast<size_t>(index)].info;
}

const char* param_group(int index) {
    if (index < 0 || index >= param_count()) return nullptr;
    const Entry& e = table().rows[static_cast<size_t>(index)];
    return e.common ? "common" : e.group;
}

bool has_param(const std::string& name) { return find(name) != nullptr; }

std::string set_param(Settings& s, const std::string& name, const std::string& value) {
    const Entry* e = find(name);
    if (!e) return "unknown parameter '" + name + "'";
    const aerostab_param_info& p = e->info;
    switch (p.type) {
        case AEROSTAB_PARAM_INT: {
            long long v;
            if (!parse_int(value, v)) return "parameter " + name + " needs an integer, got '" + value + "'";
            if (v < p.min_value || v > p.max_value) return "parameter " + name + "=" + value + " is out of range " + range_text(p);
            e->i(s) = static_cast<int>(v);
            return "";
        }
        case AEROSTAB_PARAM_DOUBLE: {
            double v;
            if (!parse_double(value, v)) return "parameter " + name + " needs a number, got '" + value + "'";
            if (v < p.min_value || v > p.max_value) return "parameter " + name + "=" + value + " is out of range " + range_text(p);
            if (name == "zoom" && v > 0.0 && v < 1.0) return "parameter zoom must be 0 (automatic) or >= 1";
            e->d(s) = v;
            return "";
        }
        case AEROSTAB_PARAM_BOOL:
            if (value == "1" || value == "true" || value == "yes" || value == "y") e->b(s) = true;
            else if (value == "0" || value == "false" || value == "no" || value == "n") e->b(s) = false;
            else return "parameter " + name + " needs 0/1, got '" + value + "'";
            return "";
        case AEROSTAB_PARAM_ENUM:
            if (!is_choice(p.choices, value)) return "parameter " + name + " must be one of " + p.choices + ", got '" + value + "'";
            e->t(s) = value;
            return "";
        case AEROSTAB_PARAM_STRING:
            if (value.find('\n') != std::string::npos) return "parameter " + name + " must be one line";
            e->t(s) = value;
            return "";
    }
    return "parameter " + name + " has an unknown type";
}

bool get_param(const Settings& s, const std::string& name, std::string& value) {
    const Entry* e = find(name);
    if (!e) return false;
    value = value_text(*e, s);
    return true;
}

std::vector<std::pair<std::string, std::string>> analysis_settings(const Settings& s) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const Entry& e : table().rows) {
        const std::string g = e.group;
        if (g == kAnalysis || g == kMotion || g == kObjects || g == kTracks) out.emplace_back(e.info.name, value_text(e, s));
    }
    return out;
}

}  // namespace aerostab::plugin
