// plugin.cpp — the C ABI of aerostab.so over core/. Every entry point checks
// its arguments and the call order, catches every exception and reports
// through a status and last_error(); nothing C++ escapes.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <opencv2/imgproc.hpp>

#include "aerostab/analyzer.hpp"
#include "aerostab/compensator.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/planar.hpp"
#include "aerostab_common/atomic_file.hpp"
#include "aerostab_plugin.h"
#include "frame_fingerprint.hpp"
#include "frame_times.hpp"
#include "number_text.hpp"
#include "param_registry.hpp"
#include "path_csv.hpp"

using namespace aerostab;

struct aerostab_instance {
    enum class State { Idle, Analyzing, Rendering };
    State state = State::Idle;
    std::string error;
    bool sized_structs = false;  // the host sets struct_size (set_host_flags)
    plugin::Settings settings;
    aerostab_stream_info info{};
    // Planar formats: each plane's geometry (from the pixel format, range and siting of the pass).
    std::vector<PlaneGeometry> planes;
    bool full_range = false;
    std::unique_ptr<Analyzer> analyzer;
    int64_t queued = 0;  // frames pushed into the analyzer
    std::vector<double> times;  // host timestamp of each pushed frame
    std::vector<std::vector<uint8_t>> fingerprints;  // of each pushed frame
    AnalysisLog log;
    bool have_log = false;  // log is a complete analysis (after end_analysis or begin_render)
    std::unique_ptr<Compensator> compensator;
    // Pass 2's stale-log check: the frames are compared with the log's
    // fingerprints; the first frame compared decides for the whole pass.
    bool check_fingerprints = false, frame_matched = false;
    std::string stale_error;  // set when the first frame compared differs
    std::unique_ptr<plugin::FrameTimes> frame_times;  // find_frame's index, made on its first call
    // detect=after: the detector on pass 2's output, and its tracks once
    // finished (per frame, input and stabilized pixels).
    std::unique_ptr<StabilizedObjectDetector> after;
    bool after_done = false;
    std::vector<std::vector<ObjectRecord>> after_input, after_stabilized;
    std::unique_ptr<RenderPlan> query_plan;  // stabilized coordinates outside pass 2
    // Read-only parameter "stage_times": CPU milliseconds per stage of the last pass.
    StageTimes analysis_times;
    double warp_ms = 0;
    int64_t rendered = 0;
    bool rendering_timed = false;  // the last pass was pass 2
};

namespace {

constexpr const char* kVersion = "aerostab 0.1.0";

// Live handles, so a call on a destroyed or foreign handle is an error, not a crash.
std::mutex g_live_mutex;
std::set<const aerostab_instance*> g_live;
thread_local std::string g_error;  // for calls without a (valid) instance

bool live(const aerostab_instance* inst) {
    std::lock_guard<std::mutex> lock(g_live_mutex);
    return g_live.count(inst) != 0;
}

aerostab_status fail(aerostab_instance* inst, aerostab_status s, const std::string& msg) {
    (inst ? inst->error : g_error) = msg;
    return s;
}

// Runs f() with the instance validated and every exception turned into a status.
template <typename F>
aerostab_status guarded(aerostab_instance* inst, F&& f) {
    if (!inst) return fail(nullptr, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if (!live(inst)) return fail(nullptr, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown or destroyed instance");
    try {
        return f();
    } catch (const LogError& e) {
        return fail(inst, AEROSTAB_ERR_LOG, e.what());
    } catch (const std::bad_alloc&) {
        return fail(inst, AEROSTAB_ERR_INTERNAL, "out of memory");
    } catch (const std::exception& e) {
        return fail(inst, AEROSTAB_ERR_INTERNAL, std::string("internal error: ") + e.what());
    } catch (...) {
        return fail(inst, AEROSTAB_ERR_INTERNAL, "internal error");
    }
}

// What a pixel format is: packed (bytes per pixel) or planar YUV (chroma
// subsampling shifts, bits per sample). False for unknown values.
struct PixelLayout {
    bool planar = false;
    int bytes_per_pixel = 0;  // packed
    int shift_x = 0, shift_y = 0, bits = 8;  // planar
};

bool pixel_layout(int32_t f, PixelLayout& p) {
    p = PixelLayout{};
    switch (f) {
    case AEROSTAB_PIX_BGR24: p.bytes_per_pixel = 3; return true;
    case AEROSTAB_PIX_RGBA32: p.bytes_per_pixel = 4; return true;
    case AEROSTAB_PIX_YUV420P: p.planar = true; p.shift_x = p.shift_y = 1; return true;
    case AEROSTAB_PIX_YUV422P: p.planar = true; p.shift_x = 1; return true;
    case AEROSTAB_PIX_YUV444P: p.planar = true; return true;
    case AEROSTAB_PIX_YUV420P10: p.planar = true; p.shift_x = p.shift_y = 1; p.bits = 10; return true;
    case AEROSTAB_PIX_YUV422P10: p.planar = true; p.shift_x = 1; p.bits = 10; return true;
    case AEROSTAB_PIX_YUV444P10: p.planar = true; p.bits = 10; return true;
    default: return false;
    }
}

// Whether a host's struct of struct_size bytes holds the member at [offset, offset + size).
bool covers(uint32_t struct_size, size_t offset, size_t size) { return struct_size >= offset + size; }

// A sized host's struct must at least reach its struct_size (all that
// existed when it came); what is appended later is read when covered.
aerostab_status check_struct_size(aerostab_instance* inst, uint32_t size, size_t min_size, const char* what) {
    if (size >= min_size) return AEROSTAB_OK;
    return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                std::string(what) + " struct_size " + std::to_string(size) + " is below " + std::to_string(min_size));
}

// The members a sized host appended (the times of pass 1); defaults otherwise.
aerostab_status check_info_tail(aerostab_instance* inst, const aerostab_stream_info* info, aerostab_stream_info& out) {
    if (!inst->sized_structs) return AEROSTAB_OK;
    const size_t min_size = offsetof(aerostab_stream_info, struct_size) + sizeof(info->struct_size);
    if (aerostab_status s = check_struct_size(inst, info->struct_size, min_size, "stream info")) return s;
    out.struct_size = info->struct_size;
    if (covers(info->struct_size, offsetof(aerostab_stream_info, times), sizeof info->times)) {
        if (info->times != AEROSTAB_TIMES_HOST && info->times != AEROSTAB_TIMES_COUNTED)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown times " + std::to_string(info->times));
        out.times = info->times;
    }
    return AEROSTAB_OK;
}

// Checks the stream info and copies it to `out`. The members appended after
// the first release are read only for planar formats: a host of that
// release passes a shorter struct (and packed formats only); those after
// them only from a sized host (check_info_tail).
aerostab_status check_info(aerostab_instance* inst, const aerostab_stream_info* info, aerostab_stream_info& out) {
    if (!info) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL stream info");
    if (info->width < 1 || info->height < 1 || info->width > 32768 || info->height > 32768)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                    "frame size " + std::to_string(info->width) + "x" + std::to_string(info->height) + " unsupported");
    PixelLayout p;
    if (!pixel_layout(info->pixfmt, p))
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unsupported pixel format " + std::to_string(info->pixfmt));
    if (info->fps_num < 0 || info->fps_den < 0) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "negative frame rate");
    out = aerostab_stream_info{};
    std::memcpy(&out, info, offsetof(aerostab_stream_info, color_range));
    if (p.planar) {
        if (info->color_range != AEROSTAB_RANGE_LIMITED && info->color_range != AEROSTAB_RANGE_FULL)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown colour range " + std::to_string(info->color_range));
        if (info->chroma_siting < AEROSTAB_CHROMA_LEFT || info->chroma_siting > AEROSTAB_CHROMA_BOTTOM)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown chroma siting " + std::to_string(info->chroma_siting));
        out.color_range = info->color_range;
        out.chroma_siting = info->chroma_siting;
    }
    return check_info_tail(inst, info, out);
}

// The pass's plane geometry (none for packed formats).
void set_planes(aerostab_instance* inst) {
    PixelLayout p;
    pixel_layout(inst->info.pixfmt, p);
    inst->planes.clear();
    inst->full_range = p.planar && inst->info.color_range == AEROSTAB_RANGE_FULL;
    if (!p.planar) return;
    const auto g = yuv_planes(p.shift_x, p.shift_y, static_cast<ChromaSiting>(inst->info.chroma_siting),
                              inst->full_range, p.bits);
    inst->planes.assign(g.begin(), g.end());
}

aerostab_status check_frame(aerostab_instance* inst, const aerostab_frame* f, const char* which) {
    const std::string w = which;
    if (!f) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL " + w + " frame");
    if (inst->sized_structs)
        if (aerostab_status s = check_struct_size(
                inst, f->struct_size, offsetof(aerostab_frame, struct_size) + sizeof(f->struct_size), which))
            return s;
    if (f->pixfmt != inst->info.pixfmt)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, w + " frame pixel format differs from the pass's");
    if (f->width != inst->info.width || f->height != inst->info.height)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                    w + " frame is " + std::to_string(f->width) + "x" + std::to_string(f->height) + ", the pass is " +
                        std::to_string(inst->info.width) + "x" + std::to_string(inst->info.height));
    PixelLayout p;
    pixel_layout(f->pixfmt, p);
    if (!p.planar) {
        if (!f->data) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, w + " frame has no data");
        if (f->stride < f->width * p.bytes_per_pixel)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, w + " frame stride is smaller than a row");
        return AEROSTAB_OK;
    }
    const int bytes = p.bits > 8 ? 2 : 1;
    for (size_t i = 0; i < 3; ++i) {
        const std::string plane = w + " frame plane " + std::to_string(i);
        if (!f->planes[i]) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, plane + " is NULL");
        const cv::Size s = plane_size(f->width, f->height, inst->planes[i]);
        if (f->plane_stride[i] < s.width * bytes)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, plane + ": stride is smaller than a row");
        // cv::Mat (and uint16_t access) need whole samples per row and aligned samples.
        if (bytes == 2 && ((f->plane_stride[i] % 2) || (reinterpret_cast<uintptr_t>(f->planes[i]) % 2)))
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, plane + ": 10-bit planes need an even stride and 2-byte alignment");
    }
    return AEROSTAB_OK;
}

// cv::Mat has no read-only view: an input frame's const pixels are only
// read through it, and render_frame's `out` points to writable memory (the ABI's contract).
uint8_t* pixels(const uint8_t* p) { return const_cast<uint8_t*>(p); }

cv::Mat wrap(const aerostab_frame* f) {
    return cv::Mat(f->height, f->width, f->pixfmt == AEROSTAB_PIX_BGR24 ? CV_8UC3 : CV_8UC4, pixels(f->data),
                   static_cast<size_t>(f->stride));
}

// The planes of a checked planar frame, as cv::Mat headers over the caller's memory.
std::vector<cv::Mat> wrap_planes(const aerostab_instance* inst, const aerostab_frame* f) {
    std::vector<cv::Mat> m(3);
    for (size_t i = 0; i < 3; ++i) {
        const PlaneGeometry& g = inst->planes[i];
        const cv::Size s = plane_size(f->width, f->height, g);
        m[i] = cv::Mat(s, g.bits > 8 ? CV_16UC1 : CV_8UC1, pixels(f->planes[i]), static_cast<size_t>(f->plane_stride[i]));
    }
    return m;
}

// Bytes a frame's pixels span (per plane for planar frames), for the overlap check.
std::vector<std::pair<const uint8_t*, const uint8_t*>> spans(const aerostab_instance* inst, const aerostab_frame* f) {
    std::vector<std::pair<const uint8_t*, const uint8_t*>> r;
    if (inst->planes.empty()) {
        r.emplace_back(f->data, f->data + static_cast<size_t>(f->stride) * f->height);
        return r;
    }
    for (const cv::Mat& m : wrap_planes(inst, f)) r.emplace_back(m.datastart, m.dataend);
    return r;
}

// A box (edge convention) through a similarity of a w x h frame: the box
// around the four mapped corners.
cv::Rect2d map_box(double x, double y, double w, double h, const Similarity& s, int fw, int fh) {
    const cv::Matx23d A = s.to_pixel_affine(fw, fh);
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const cv::Point2d c : {cv::Point2d(x, y), cv::Point2d(x + w, y), cv::Point2d(x, y + h), cv::Point2d(x + w, y + h)}) {
        const cv::Point2d q(c.x - 0.5, c.y - 0.5);
        const double u = A(0, 0) * q.x + A(0, 1) * q.y + A(0, 2) + 0.5, v = A(1, 0) * q.x + A(1, 1) * q.y + A(1, 2) + 0.5;
        x0 = std::min(x0, u);
        x1 = std::max(x1, u);
        y0 = std::min(y0, v);
        y1 = std::max(y1, v);
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

ObjectRecord mapped(const ObjectRecord& o, const Similarity& s, int fw, int fh) {
    ObjectRecord r = o;
    const cv::Rect2d b = map_box(o.x, o.y, o.w, o.h, s, fw, fh);
    r.x = b.x;
    r.y = b.y;
    r.w = b.width;
    r.h = b.height;
    return r;
}

// "param detect integrated"; logs written before the parameter registry say "param objects integrated".
bool log_has_objects(const AnalysisLog& log) {
    for (const auto& [k, v] : log.params)
        if ((k == "detect" || k == "objects") && v == "integrated") return true;
    return false;
}

// Ends detect=after: its tracks, per frame, in both coordinate systems.
void finish_after(aerostab_instance* inst) {
    if (!inst->after || inst->after_done) return;
    const size_t n = inst->log.frames.size();
    inst->after_input.assign(n, {});
    inst->after_stabilized.assign(n, {});
    const RenderPlan& plan = inst->compensator->plan();
    const int w = inst->info.width, h = inst->info.height;
    for (const FinishedTrack& t : inst->after->finish())
        for (const TrackPoint& p : t.points) {
            if (p.frame < 0 || p.frame >= static_cast<int64_t>(n)) continue;
            ObjectRecord o;
            o.track_id = t.id;
            o.x = p.box.x;
            o.y = p.box.y;
            o.w = p.box.width;
            o.h = p.box.height;
            o.confidence = p.confidence;
            o.state = p.measured ? ObjectState::Measured : ObjectState::Predicted;
            inst->after_stabilized[static_cast<size_t>(p.frame)].push_back(o);
            inst->after_input[static_cast<size_t>(p.frame)].push_back(
                mapped(o, plan.corrections[static_cast<size_t>(p.frame)].inverse(), w, h));
        }
    auto by_id = [](const ObjectRecord& a, const ObjectRecord& b) { return a.track_id < b.track_id; };
    for (auto& f : inst->after_input) std::sort(f.begin(), f.end(), by_id);
    for (auto& f : inst->after_stabilized) std::sort(f.begin(), f.end(), by_id);
    inst->after.reset();
    inst->after_done = true;
}

// Boxes with their ids in `colour`, as in the paper's figures (red).
void draw_objects(cv::Mat& dst, const std::vector<std::pair<int, cv::Rect2d>>& boxes, const cv::Scalar& red) {
    const int t = std::max(1, dst.rows / 540);
    for (const auto& [id, b] : boxes) {
        const cv::Rect r(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                         std::max(1, static_cast<int>(std::lround(b.width))), std::max(1, static_cast<int>(std::lround(b.height))));
        cv::rectangle(dst, r, red, t);
        cv::putText(dst, std::to_string(id), cv::Point(r.x, std::max(8 * t, r.y - 2)), cv::FONT_HERSHEY_SIMPLEX, 0.35 * t,
                    red, 1, cv::LINE_AA);
    }
}

// The same boxes on a planar frame: drawn once into a luma-sized mask, which
// each plane takes at its own resolution (a chroma sample is painted when
// any luma pixel it stands for is), so Y and chroma stay aligned.
void draw_objects_planar(std::vector<cv::Mat>& planes, const std::vector<PlaneGeometry>& geometry, bool full_range,
                         const std::vector<std::pair<int, cv::Rect2d>>& boxes) {
    if (boxes.empty()) return;
    cv::Mat mask = cv::Mat::zeros(planes[0].size(), CV_8U);
    draw_objects(mask, boxes, cv::Scalar(255));
    // Red (R=255, G=B=0) in BT.601 Y'CbCr, 8-bit limited / full range.
    const double limited[3] = {81, 90, 240}, full[3] = {76, 85, 255};
    cv::Mat sub;
    for (size_t i = 0; i < planes.size(); ++i) {
        const PlaneGeometry& g = geometry[i];
        const double v = (full_range ? full[i] : limited[i]) * (1 << (g.bits - 8));
        if (planes[i].size() == mask.size()) {
            planes[i].setTo(cv::Scalar(v), mask);
            continue;
        }
        cv::resize(mask, sub, planes[i].size(), 0, 0, cv::INTER_AREA);
        planes[i].setTo(cv::Scalar(v), sub);
    }
}

// Moves finished analyses from the analyzer into the log, in frame order.
void collect(aerostab_instance* inst, bool wait) {
    FrameAnalysis a;
    while (inst->analyzer->next(a, wait)) {
        const size_t k = static_cast<size_t>(a.record.index);
        a.record.time = inst->times[k];
        a.record.fingerprint = std::move(inst->fingerprints[k]);
        inst->log.frames.push_back(a.record);
    }
}

// What a checked frame looks like (frame_fingerprint.hpp).
std::vector<uint8_t> fingerprint_of(const aerostab_instance* inst, const aerostab_frame* f) {
    if (inst->planes.empty()) return plugin::fingerprint_packed(wrap(f), f->pixfmt == AEROSTAB_PIX_RGBA32);
    return plugin::fingerprint_luma(wrap_planes(inst, f)[0], inst->planes[0].bits);
}

const char* api_version_string() { return kVersion; }

aerostab_instance* api_create() {
    try {
        auto* inst = new aerostab_instance;
        std::lock_guard<std::mutex> lock(g_live_mutex);
        g_live.insert(inst);
        return inst;
    } catch (...) {
        g_error = "out of memory";
        return nullptr;
    }
}

void api_destroy(aerostab_instance* inst) {
    if (!inst) return;
    {
        std::lock_guard<std::mutex> lock(g_live_mutex);
        if (!g_live.erase(inst)) return;  // double destroy: ignore
    }
    delete inst;
}

int api_param_count() {
    return plugin::param_count();
}

aerostab_status api_param_info(int index, aerostab_param_info* out) {
    const aerostab_param_info* p = plugin::param_info(index);
    if (!out) return fail(nullptr, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL output");
    if (!p) return fail(nullptr, AEROSTAB_ERR_INVALID_ARGUMENT, "parameter index out of range");
    *out = *p;
    return AEROSTAB_OK;
}

aerostab_status api_set_param(aerostab_instance* inst, const char* name, const char* value) {
    return guarded(inst, [&] {
        if (!name || !value) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL parameter name or value");
        if (!plugin::has_param(name))
            return fail(inst, AEROSTAB_ERR_UNKNOWN_PARAM, std::string("unknown parameter '") + name + "'");
        const std::string err = plugin::set_param(inst->settings, name, value);
        return err.empty() ? AEROSTAB_OK : fail(inst, AEROSTAB_ERR_BAD_VALUE, err);
    });
}

// One line on what pass 1 found: how many frames could not be measured and
// why, the scene cuts, the tracks (aerohost prints it).
std::string analysis_summary(const AnalysisLog& log) {
    int64_t failed = 0, blank = 0, large = 0, bridged = 0, cuts = 0;
    std::set<int> tracks;
    for (const auto& f : log.frames) {
        failed += (f.flags & kFlagFailed) != 0;
        blank += (f.flags & kFlagBlank) != 0;
        large += (f.flags & kFlagLarge) != 0;
        bridged += (f.flags & kFlagBridge) != 0;
        cuts += (f.flags & kFlagCut) != 0;
        for (const auto& o : f.objects) tracks.insert(o.track_id);
    }
    std::string s = std::to_string(log.frames.size()) + " frames";
    if (failed) {
        s += "; " + std::to_string(failed) + " without an estimate, interpolated";
        std::string why;
        if (blank) why += std::to_string(blank) + " without texture";
        if (large) why += (why.empty() ? "" : ", ") + std::to_string(large) + " with too large a motion";
        if (!why.empty()) s += " (" + why + ")";
    }
    if (bridged) s += "; " + std::to_string(bridged) + " matched across blank frames";
    if (cuts) s += "; " + std::to_string(cuts) + (cuts == 1 ? " scene cut" : " scene cuts") + " (the path restarts)";
    if (!tracks.empty())
        s += "; " + std::to_string(tracks.size()) + (tracks.size() == 1 ? " moving-object track" : " moving-object tracks");
    return s;
}

// "frames=N name=ms ...": CPU milliseconds per stage over the last pass
// (all threads), for aerohost --stats.
std::string stage_times_text(const aerostab_instance& inst) {
    char b[256];
    if (inst.rendering_timed) {
        std::snprintf(b, sizeof b, "frames=%lld warp=%.1f", static_cast<long long>(inst.rendered), inst.warp_ms);
    } else {
        const StageTimes& t = inst.analysis_times;
        std::snprintf(b, sizeof b, "frames=%lld prepare=%.1f features=%.1f matching=%.1f ransac=%.1f detection=%.1f",
                      static_cast<long long>(t.frames), t.prepare, t.features, t.matching, t.ransac, t.detection);
    }
    return b;
}

// The read-only "log_times" and "log_fingerprints" (after begin_render) in
// `text`; text stays empty for other names.
aerostab_status stale_check_value(aerostab_instance* inst, const char* name, std::string& text) {
    const bool times = std::strcmp(name, "log_times") == 0;
    if (!times && std::strcmp(name, "log_fingerprints") != 0) return AEROSTAB_OK;
    if (inst->state != aerostab_instance::State::Rendering)
        return fail(inst, AEROSTAB_ERR_STATE, std::string(name) + " comes after begin_render");
    const LogTimes t = inst->log.times;
    if (times) text = t == LogTimes::Host ? "host" : t == LogTimes::Counted ? "counted" : "unknown";
    else text = inst->check_fingerprints ? "1" : "0";
    return AEROSTAB_OK;
}

aerostab_status api_get_param(aerostab_instance* inst, const char* name, char* buf, size_t size) {
    return guarded(inst, [&] {
        if (!name || !buf) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL parameter name or buffer");
        if (std::strcmp(name, "log_frames") == 0) {
            if (!inst->have_log) return fail(inst, AEROSTAB_ERR_STATE, "no log yet: log_frames comes after end_analysis or begin_render");
            const std::string text = std::to_string(inst->log.frames.size());
            if (text.size() + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
            std::memcpy(buf, text.c_str(), text.size() + 1);
            return AEROSTAB_OK;
        }
        if (std::strcmp(name, "analysis_summary") == 0) {
            if (!inst->have_log) return fail(inst, AEROSTAB_ERR_STATE, "no analysis yet: analysis_summary comes after end_analysis");
            const std::string text = analysis_summary(inst->log);
            if (text.size() + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
            std::memcpy(buf, text.c_str(), text.size() + 1);
            return AEROSTAB_OK;
        }
        if (std::strcmp(name, "stage_times") == 0) {
            const std::string text = stage_times_text(*inst);
            if (text.size() + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
            std::memcpy(buf, text.c_str(), text.size() + 1);
            return AEROSTAB_OK;
        }
        std::string text;
        if (aerostab_status s = stale_check_value(inst, name, text)) return s;
        if (!text.empty()) {
            if (text.size() + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
            std::memcpy(buf, text.c_str(), text.size() + 1);
            return AEROSTAB_OK;
        }
        std::string value;
        if (!plugin::get_param(inst->settings, name, value))
            return fail(inst, AEROSTAB_ERR_UNKNOWN_PARAM, std::string("unknown parameter '") + name + "'");
        if (value.size() + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
        std::memcpy(buf, value.c_str(), value.size() + 1);
        return AEROSTAB_OK;
    });
}

// What pass 2 checks a log against: how the times count and the frames' fingerprints.
void record_stale_check_fields(AnalysisLog& log, const aerostab_stream_info& si) {
    PixelLayout p;
    pixel_layout(si.pixfmt, p);
    log.times = si.times == AEROSTAB_TIMES_COUNTED ? LogTimes::Counted : LogTimes::Host;
    log.fingerprints = FingerprintGrid{plugin::kFingerprintCols, plugin::kFingerprintRows, plugin::fingerprint_source(p.planar)};
}

aerostab_status api_begin_analysis(aerostab_instance* inst, const aerostab_stream_info* info) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Idle)
            return fail(inst, AEROSTAB_ERR_STATE, "begin_analysis during another pass");
        aerostab_stream_info si;
        if (aerostab_status s = check_info(inst, info, si)) return s;
        if (inst->settings.log.empty())
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "parameter 'log' (the log path) is not set");
        const AnalysisParams ap = inst->settings.analysis_params();
        try {
            inst->analyzer = std::make_unique<Analyzer>(ap, cv::Size(info->width, info->height));
        } catch (const std::invalid_argument& e) {
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
        }
        inst->info = si;
        set_planes(inst);
        inst->queued = 0;
        inst->times.clear();
        inst->fingerprints.clear();
        inst->log = AnalysisLog{};
        inst->log.width = info->width;
        inst->log.height = info->height;
        inst->log.fps_num = info->fps_num;
        inst->log.fps_den = info->fps_den > 0 ? info->fps_den : 1;
        inst->log.analysis_width = inst->analyzer->analysis_size().width;
        inst->log.analysis_height = inst->analyzer->analysis_size().height;
        inst->log.params = plugin::analysis_settings(inst->settings);
        record_stale_check_fields(inst->log, si);
        inst->have_log = false;
        if (info->frame_count > 0) inst->log.frames.reserve(static_cast<size_t>(info->frame_count));
        inst->state = aerostab_instance::State::Analyzing;
        return AEROSTAB_OK;
    });
}

aerostab_status api_analyze_frame(aerostab_instance* inst, const aerostab_frame* frame) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "analyze_frame outside begin_analysis/end_analysis");
        if (aerostab_status s = check_frame(inst, frame, "input")) return s;
        if (frame->index != inst->queued)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                        "frames must be analysed in order: got index " + std::to_string(frame->index) + ", expected " +
                            std::to_string(inst->queued));
        if (inst->planes.empty()) {
            inst->analyzer->push(wrap(frame));
        } else {
            // Y is the grey image: no colour conversion (levels only, see luma_to_grey).
            const cv::Mat y = wrap_planes(inst, frame)[0];
            inst->analyzer->push(luma_to_grey(y, inst->full_range, inst->planes[0].bits));
        }
        inst->times.push_back(frame->timestamp);
        inst->fingerprints.push_back(fingerprint_of(inst, frame));
        ++inst->queued;
        collect(inst, false);
        return AEROSTAB_OK;
    });
}

aerostab_status api_end_analysis(aerostab_instance* inst) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "end_analysis without begin_analysis");
        inst->state = aerostab_instance::State::Idle;
        collect(inst, true);
        if (inst->analyzer && !inst->log.frames.empty()) {
            auto objects = inst->analyzer->finish_objects(static_cast<int64_t>(inst->log.frames.size()));
            for (size_t k = 0; k < objects.size(); ++k) inst->log.frames[k].objects = std::move(objects[k]);
        }
        if (inst->analyzer) inst->analysis_times = inst->analyzer->stage_times();
        inst->rendering_timed = false;
        inst->analyzer.reset();
        inst->have_log = !inst->log.frames.empty();
        inst->query_plan.reset();
        if (inst->log.frames.empty()) return fail(inst, AEROSTAB_ERR_STATE, "no frame was analysed; no log written");
        // Write beside the target and rename, so a failed write never leaves a log that looks complete.
        const std::string path = inst->settings.log;
        std::string why;
        if (!aerostab_common::write_file_atomically(path, format_log(inst->log), why))
            return fail(inst, AEROSTAB_ERR_IO, "cannot write log " + path + ": " + why);
        return AEROSTAB_OK;
    });
}

aerostab_status api_begin_render(aerostab_instance* inst, const aerostab_stream_info* info) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Idle)
            return fail(inst, AEROSTAB_ERR_STATE, "begin_render during another pass");
        aerostab_stream_info si;
        if (aerostab_status s = check_info(inst, info, si)) return s;
        const std::string path = inst->settings.log;
        if (path.empty()) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "parameter 'log' (the log path) is not set");
        std::ifstream in(path, std::ios::binary);
        if (!in) return fail(inst, AEROSTAB_ERR_IO, "cannot read log " + path + ": " + std::strerror(errno));
        std::ostringstream text;
        text << in.rdbuf();
        AnalysisLog log;
        try {
            log = parse_log(text.str());
        } catch (const LogError& e) {
            return fail(inst, AEROSTAB_ERR_LOG, path + ": " + e.what());
        }
        // The frei0r filter wrote its counting in a comment before the log had `times`.
        if (log.times == LogTimes::Unknown && text.str().find("\n# frei0r-timing counted\n") != std::string::npos)
            log.times = LogTimes::Counted;
        if (log.width != info->width || log.height != info->height)
            return fail(inst, AEROSTAB_ERR_LOG,
                        path + " was made for " + std::to_string(log.width) + "x" + std::to_string(log.height) +
                            " frames, this stream is " + std::to_string(info->width) + "x" +
                            std::to_string(info->height));
        if (info->frame_count >= 0 && info->frame_count != static_cast<int64_t>(log.frames.size()))
            return fail(inst, AEROSTAB_ERR_LOG,
                        path + " has " + std::to_string(log.frames.size()) + " frames, this stream has " +
                            std::to_string(info->frame_count));
        RenderPlan plan;
        try {
            plan = plan_render(log, inst->settings.render);
        } catch (const std::invalid_argument& e) {
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
        }
        if (const std::string& csv = inst->settings.path_csv; !csv.empty()) {
            std::string why;
            if (!aerostab_common::write_file_atomically(csv, plugin::path_csv_text(plan, info->width, info->height,
                                                                  inst->settings.render.smoother), why))
                return fail(inst, AEROSTAB_ERR_IO, "cannot write path_csv " + csv + ": " + why);
        }
        inst->rendering_timed = true;
        inst->warp_ms = 0;
        inst->rendered = 0;
        inst->compensator = std::make_unique<Compensator>(std::move(plan),
                                                          make_border_filler(inst->settings.render.border), info->width,
                                                          info->height, inst->settings.interpolation_flag());
        inst->after.reset();
        inst->after_done = false;
        inst->after_input.clear();
        inst->after_stabilized.clear();
        inst->query_plan.reset();
        if (inst->settings.detect == "after") {
            const AnalysisParams ap = inst->settings.analysis_params();
            try {
                inst->after = std::make_unique<StabilizedObjectDetector>(
                    inst->settings.analysis.objects, cv::Size(info->width, info->height), ap.analysis_width,
                    ap.detector, ap.detector_params, ap.ratio, inst->settings.detect_registration);
            } catch (const std::invalid_argument& e) {
                return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
            }
        }
        inst->log = std::move(log);
        inst->have_log = true;
        inst->info = si;
        set_planes(inst);
        const FingerprintGrid& g = inst->log.fingerprints;
        inst->check_fingerprints = g == FingerprintGrid{plugin::kFingerprintCols, plugin::kFingerprintRows,
                                                        plugin::fingerprint_source(!inst->planes.empty())};
        inst->frame_matched = false;
        inst->stale_error.clear();
        inst->frame_times.reset();
        inst->state = aerostab_instance::State::Rendering;
        return AEROSTAB_OK;
    });
}

// The stale-log check of a frame in the log (see render_frame in the header).
aerostab_status check_fingerprint(aerostab_instance* inst, const aerostab_frame* in) {
    if (!inst->check_fingerprints) return AEROSTAB_OK;
    if (!inst->stale_error.empty()) return fail(inst, AEROSTAB_ERR_WRONG_FRAME, inst->stale_error);
    const auto& logged = inst->log.frames[static_cast<size_t>(in->index)].fingerprint;
    const double d = plugin::fingerprint_distance(fingerprint_of(inst, in), logged);
    if (d <= plugin::kFingerprintTolerance) {
        inst->frame_matched = true;
        return AEROSTAB_OK;
    }
    const std::string why = "the frame at time " + plugin::number_text(in->timestamp) + " does not look like frame " +
                            std::to_string(in->index) + " analysed in pass 1 (difference " +
                            plugin::number_text(std::round(d * 10) / 10) + " levels)";
    if (inst->frame_matched) return fail(inst, AEROSTAB_ERR_WRONG_FRAME, why);
    // The first frame decides for the pass: a log from another clip must not
    // stabilize the frames that happen to look alike.
    inst->stale_error = why + ": the log is from another clip, or the clip's start changed; run pass 1 again";
    return fail(inst, AEROSTAB_ERR_WRONG_FRAME, inst->stale_error);
}

aerostab_status api_render_frame(aerostab_instance* inst, const aerostab_frame* in, aerostab_frame* out) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "render_frame outside begin_render/end_render");
        if (aerostab_status s = check_frame(inst, in, "input")) return s;
        if (aerostab_status s = check_frame(inst, out, "output")) return s;
        for (const auto& a : spans(inst, in))
            for (const auto& b : spans(inst, out))
                if (a.first < b.second && b.first < a.second)
                    return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "input and output frames overlap");
        const bool planar = !inst->planes.empty();
        cv::Mat src, dst;
        std::vector<cv::Mat> src_planes, dst_planes;
        if (planar) {
            src_planes = wrap_planes(inst, in);
            dst_planes = wrap_planes(inst, out);
        } else {
            src = wrap(in);
            dst = wrap(out);
        }
        // never garbage: a frame that cannot be rendered passes through unchanged
        const auto pass_through = [&] {
            if (planar)
                for (size_t i = 0; i < src_planes.size(); ++i) src_planes[i].copyTo(dst_planes[i]);
            else
                src.copyTo(dst);
        };
        if (in->index < 0 || in->index >= inst->compensator->frame_count()) {
            pass_through();
            return fail(inst, AEROSTAB_ERR_LOG,
                        "frame " + std::to_string(in->index) + " is not in the log (" +
                            std::to_string(inst->compensator->frame_count()) + " frames); passed through unchanged");
        }
        if (aerostab_status s = check_fingerprint(inst, in)) {
            pass_through();
            return s;
        }
        const auto warp_start = std::chrono::steady_clock::now();
        if (planar)
            inst->compensator->render_planes(src_planes, dst_planes, inst->planes, in->index);
        else
            inst->compensator->render(src, dst, in->index);
        inst->warp_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - warp_start).count();
        ++inst->rendered;
        if (inst->after && !inst->after_done) {  // before anything is drawn on it
            if (planar)
                inst->after->push(luma_to_grey(dst_planes[0], inst->full_range, inst->planes[0].bits), in->index);
            else
                inst->after->push(dst, in->index);
        }
        if (inst->settings.draw_tracks) {
            std::vector<std::pair<int, cv::Rect2d>> boxes;
            if (inst->after) {
                boxes = inst->after->current();
            } else if (inst->after_done) {
                for (const auto& o : inst->after_stabilized[static_cast<size_t>(in->index)])
                    boxes.emplace_back(o.track_id, cv::Rect2d(o.x, o.y, o.w, o.h));
            } else {
                const Similarity& c = inst->compensator->plan().corrections[static_cast<size_t>(in->index)];
                for (const auto& o : inst->log.frames[static_cast<size_t>(in->index)].objects)
                    boxes.emplace_back(o.track_id, map_box(o.x, o.y, o.w, o.h, c, in->width, in->height));
            }
            if (planar)
                draw_objects_planar(dst_planes, inst->planes, inst->full_range, boxes);
            else
                draw_objects(dst, boxes,
                             in->pixfmt == AEROSTAB_PIX_RGBA32 ? cv::Scalar(255, 0, 0, 255) : cv::Scalar(0, 0, 255));
        }
        return AEROSTAB_OK;
    });
}

aerostab_status api_end_render(aerostab_instance* inst) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "end_render without begin_render");
        finish_after(inst);
        inst->compensator.reset();
        inst->state = aerostab_instance::State::Idle;
        return AEROSTAB_OK;
    });
}

aerostab_status api_get_objects(aerostab_instance* inst, int64_t frame, int32_t coords, aerostab_object* out,
                                size_t capacity, size_t* count) {
    return guarded(inst, [&] {
        if (!count) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL count");
        *count = 0;
        if (coords != AEROSTAB_COORDS_INPUT && coords != AEROSTAB_COORDS_STABILIZED)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown coordinates " + std::to_string(coords));
        if (inst->state == aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "get_objects during pass 1 (the tracks are known at end_analysis)");
        if (!inst->have_log)
            return fail(inst, AEROSTAB_ERR_STATE, "get_objects needs end_analysis or begin_render first");
        const int64_t n = static_cast<int64_t>(inst->log.frames.size());
        if (frame < 0 || frame >= n)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                        "frame " + std::to_string(frame) + " is not in the clip (" + std::to_string(n) + " frames)");
        const bool after = inst->after || inst->after_done;
        if (!after && !log_has_objects(inst->log))
            return fail(inst, AEROSTAB_ERR_STATE,
                        inst->settings.detect == "after"
                            ? "detect=after: the objects are known once pass 2 has rendered the frames"
                            : "no moving-object detection ran (the log has none; set detect=integrated for pass 1)");
        std::vector<ObjectRecord> recs;
        if (after) {
            finish_after(inst);
            recs = (coords == AEROSTAB_COORDS_INPUT ? inst->after_input : inst->after_stabilized)[static_cast<size_t>(frame)];
        } else {
            recs = inst->log.frames[static_cast<size_t>(frame)].objects;
            if (coords == AEROSTAB_COORDS_STABILIZED) {
                const RenderPlan* plan = inst->compensator ? &inst->compensator->plan() : inst->query_plan.get();
                if (!plan) {
                    try {
                        inst->query_plan = std::make_unique<RenderPlan>(plan_render(inst->log, inst->settings.render));
                    } catch (const std::invalid_argument& e) {
                        return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
                    }
                    plan = inst->query_plan.get();
                }
                for (auto& o : recs)
                    o = mapped(o, plan->corrections[static_cast<size_t>(frame)], inst->log.width, inst->log.height);
            }
        }
        *count = recs.size();
        if (!out) return AEROSTAB_OK;
        if (capacity < recs.size())
            return fail(inst, AEROSTAB_ERR_BAD_VALUE,
                        "buffer too small: frame " + std::to_string(frame) + " has " + std::to_string(recs.size()) +
                            " objects, room for " + std::to_string(capacity));
        for (size_t i = 0; i < recs.size(); ++i) {
            aerostab_object& o = out[i];
            o.frame = frame;
            o.track_id = recs[i].track_id;
            o.state = recs[i].state == ObjectState::Measured ? AEROSTAB_OBJECT_MEASURED : AEROSTAB_OBJECT_PREDICTED;
            o.x = recs[i].x;
            o.y = recs[i].y;
            o.w = recs[i].w;
            o.h = recs[i].h;
            o.confidence = recs[i].confidence;
        }
        return AEROSTAB_OK;
    });
}

int32_t api_supports_pixfmt(int32_t pixfmt) {
    PixelLayout p;
    return pixel_layout(pixfmt, p) ? 1 : 0;
}

const char* api_param_group(int index) { return plugin::param_group(index); }

aerostab_status api_set_host_flags(aerostab_instance* inst, uint32_t flags) {
    return guarded(inst, [&] {
        if (flags & ~AEROSTAB_HOST_SIZED_STRUCTS)
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, "unknown host flags " + std::to_string(flags));
        if (inst->state != aerostab_instance::State::Idle)
            return fail(inst, AEROSTAB_ERR_STATE, "set_host_flags during a pass");
        inst->sized_structs = (flags & AEROSTAB_HOST_SIZED_STRUCTS) != 0;
        return AEROSTAB_OK;
    });
}

aerostab_status api_find_frame(aerostab_instance* inst, double time, int64_t* index) {
    return guarded(inst, [&] {
        if (!index) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL index");
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "find_frame outside begin_render/end_render");
        if (!inst->frame_times) inst->frame_times = std::make_unique<plugin::FrameTimes>(inst->log, inst->settings.log);
        const plugin::FrameTimes& t = *inst->frame_times;
        if (!t.error().empty()) return fail(inst, AEROSTAB_ERR_LOG, t.error());
        std::string why;
        return t.find(time, *index, why) ? AEROSTAB_OK : fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, why);
    });
}

aerostab_status api_add_log_comment(aerostab_instance* inst, const char* text) {
    return guarded(inst, [&] {
        if (!text) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL comment");
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "add_log_comment outside begin_analysis/end_analysis");
        const std::string line = text;
        if (line.find_first_of("\r\n") != std::string::npos)
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, "a log comment is one line (no CR or LF)");
        inst->log.comments.push_back(line);
        return AEROSTAB_OK;
    });
}

const char* api_last_error(const aerostab_instance* inst) {
    if (inst && live(inst)) return inst->error.c_str();
    return g_error.c_str();
}

const aerostab_api kApi = {
    AEROSTAB_ABI_VERSION, sizeof(aerostab_api), api_version_string, api_create,       api_destroy,
    api_param_count,      api_param_info,       api_set_param,      api_get_param,    api_begin_analysis,
    api_analyze_frame,    api_end_analysis,     api_begin_render,   api_render_frame, api_end_render,
    api_last_error,       api_get_objects,      api_supports_pixfmt, api_param_group, api_set_host_flags,
    api_find_frame,       api_add_log_comment,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const aerostab_api* aerostab_get_api(uint32_t host_abi_version) {
    return host_abi_version == AEROSTAB_ABI_VERSION ? &kApi : nullptr;
}
