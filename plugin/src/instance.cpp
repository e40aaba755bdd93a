// instance.cpp — the live-handle registry, the failure path and the checks
// and wrappers of the ABI's stream and frame structs.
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
#include <set>
#include <sstream>
#include <string>
#include <opencv2/imgproc.hpp>
#include <mutex>

#include "frame_fingerprint.hpp"
#include "instance.hpp"

using namespace aerostab;

namespace aerostab::plugin {

namespace {

// Live handles, so a call on a destroyed or foreign handle is an error, not a crash.
std::mutex g_live_mutex;
std::set<const aerostab_instance*> g_live;

}  // namespace

std::string& thread_error() {
    thread_local std::string error;  // for calls without a (valid) instance
    return error;
}

void add_live(const aerostab_instance* inst) {
    std::lock_guard<std::mutex> lock(g_live_mutex);
    g_live.insert(inst);
}

bool remove_live(const aerostab_instance* inst) {
    std::lock_guard<std::mutex> lock(g_live_mutex);
    return g_live.erase(inst) != 0;
}

bool live(const aerostab_instance* inst) {
    std::lock_guard<std::mutex> lock(g_live_mutex);
    return g_live.count(inst) != 0;
}

aerostab_status fail(aerostab_instance* inst, aerostab_status s, const std::string& msg) {
    (inst ? inst->error : thread_error()) = msg;
    return s;
}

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

// What a checked frame looks like (frame_fingerprint.hpp).
std::vector<uint8_t> fingerprint_of(const aerostab_instance* inst, const aerostab_frame* f) {
    if (inst->planes.empty()) return plugin::fingerprint_packed(wrap(f), f->pixfmt == AEROSTAB_PIX_RGBA32);
    return plugin::fingerprint_luma(wrap_planes(inst, f)[0], inst->planes[0].bits);
}

}  // namespace aerostab::plugin
