// instance.hpp — what the files of the C ABI share: the instance behind
// an aerostab_instance handle, the guard every entry point runs in, the
// checks and wrappers of the ABI's structs, and the entry points the table
// (entry_points.cpp) lists. Internal to aerostab.so.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/analyzer.hpp"
#include "aerostab/compensator.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/neighbour_fill.hpp"
#include "aerostab/planar.hpp"
#include "aerostab_plugin.h"
#include "frame_times.hpp"
#include "param_registry.hpp"

using namespace aerostab;

// The state behind a handle.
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
    // border=fill: the neighbour filler, made on the pass's first frame (render_frame:
    // past frames only; render_push: both sides, the output lagging its delay).
    std::unique_ptr<NeighbourFill> fill;
    enum class RenderMode { None, Frame, Queued };
    RenderMode render_mode = RenderMode::None;  // how this pass renders, from its first frame
    int64_t push_next = 0, out_next = 0;  // queued: the next index pushed, the next one out
    std::deque<double> queue_times;       // queued: timestamps of the frames pushed, not yet out
    int64_t last_rendered = -1;  // index of the frame rendered last (render_mask)
    cv::Mat last_mask;           // its validity mask (border=fill; empty for other borders)
    // Read-only parameter "stage_times": CPU milliseconds per stage of the last pass.
    StageTimes analysis_times;
    double warp_ms = 0;
    int64_t rendered = 0;
    bool rendering_timed = false;  // the last pass was pass 2
};

namespace aerostab::plugin {

// Live handles, so a call on a destroyed or foreign handle is an error, not a crash.
void add_live(const aerostab_instance* inst);
bool remove_live(const aerostab_instance* inst);  // false when it was not live
bool live(const aerostab_instance* inst);
aerostab_status fail(aerostab_instance* inst, aerostab_status s, const std::string& msg);
// The message of the last failed call without a (valid) instance, in this thread.
std::string& thread_error();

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

bool pixel_layout(int32_t f, PixelLayout& p);
aerostab_status check_struct_size(aerostab_instance* inst, uint32_t size, size_t min_size, const char* what);
aerostab_status check_info(aerostab_instance* inst, const aerostab_stream_info* info, aerostab_stream_info& out);
// The pass's plane geometry (none for packed formats).
void set_planes(aerostab_instance* inst);
aerostab_status check_frame(aerostab_instance* inst, const aerostab_frame* f, const char* which);
// cv::Mat has no read-only view: an input frame's const pixels are only
// read through it, and render_frame's `out` points to writable memory (the ABI's contract).
inline uint8_t* pixels(const uint8_t* p) { return const_cast<uint8_t*>(p); }
cv::Mat wrap(const aerostab_frame* f);
// The planes of a checked planar frame, as cv::Mat headers over the caller's memory.
std::vector<cv::Mat> wrap_planes(const aerostab_instance* inst, const aerostab_frame* f);
// Bytes a frame's pixels span (per plane for planar frames), for the overlap check.
std::vector<std::pair<const uint8_t*, const uint8_t*>> spans(const aerostab_instance* inst, const aerostab_frame* f);
// What a checked frame looks like (frame_fingerprint.hpp).
std::vector<uint8_t> fingerprint_of(const aerostab_instance* inst, const aerostab_frame* f);

// objects.cpp
// A box (edge convention) through a similarity of a w x h frame: the box
// around the four mapped corners.
cv::Rect2d map_box(double x, double y, double w, double h, const Similarity& s, int fw, int fh);
ObjectRecord mapped(const ObjectRecord& o, const Similarity& s, int fw, int fh);
// "param detect integrated"; logs written before the parameter registry say "param objects integrated".
bool log_has_objects(const AnalysisLog& log);
// Ends detect=after: its tracks, per frame, in both coordinate systems.
void finish_after(aerostab_instance* inst);

// analysis.cpp
// One line on what pass 1 found: how many frames could not be measured and
// why, the scene cuts, the tracks (aerohost prints it).
std::string analysis_summary(const AnalysisLog& log);

// The entry points (entry_points.cpp lists them in the table).
const char* api_version_string();
aerostab_instance* api_create();
void api_destroy(aerostab_instance* inst);
int api_param_count();
aerostab_status api_param_info(int index, aerostab_param_info* out);
aerostab_status api_set_param(aerostab_instance* inst, const char* name, const char* value);
aerostab_status api_get_param(aerostab_instance* inst, const char* name, char* buf, size_t size);
aerostab_status api_begin_analysis(aerostab_instance* inst, const aerostab_stream_info* info);
aerostab_status api_analyze_frame(aerostab_instance* inst, const aerostab_frame* frame);
aerostab_status api_end_analysis(aerostab_instance* inst);
aerostab_status api_begin_render(aerostab_instance* inst, const aerostab_stream_info* info);
aerostab_status api_render_frame(aerostab_instance* inst, const aerostab_frame* in, aerostab_frame* out);
aerostab_status api_end_render(aerostab_instance* inst);
aerostab_status api_get_objects(aerostab_instance* inst, int64_t frame, int32_t coords, aerostab_object* out,
                                size_t capacity, size_t* count);
int32_t api_supports_pixfmt(int32_t pixfmt);
const char* api_param_group(int index);
aerostab_status api_set_host_flags(aerostab_instance* inst, uint32_t flags);
aerostab_status api_find_frame(aerostab_instance* inst, double time, int64_t* index);
aerostab_status api_add_log_comment(aerostab_instance* inst, const char* text);
const char* api_last_error(const aerostab_instance* inst);
aerostab_status api_render_push(aerostab_instance* inst, const aerostab_frame* in, aerostab_frame* out,
                                int32_t* produced);
aerostab_status api_render_pull(aerostab_instance* inst, aerostab_frame* out, int32_t* produced);
aerostab_status api_render_mask(aerostab_instance* inst, int64_t frame, uint8_t* mask, int32_t stride);

}  // namespace aerostab::plugin
