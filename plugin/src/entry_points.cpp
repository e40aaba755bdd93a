// entry_points.cpp — the C ABI of aerostab.so over core/: the function
// table and the entry points of no particular pass (instances, parameters,
// host flags). Every entry point checks its arguments and the call order,
// catches every exception and reports through a status and last_error();
// nothing C++ escapes (guarded(), instance.hpp).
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

#include "instance.hpp"

using namespace aerostab;

namespace aerostab::plugin {

namespace {

constexpr const char* kVersion = "aerostab 0.1.0";

// "frames=N name=ms ... fallbacks=F": CPU milliseconds per stage over the
// last pass (all threads), and the frames that tracking lost (matched by
// descriptors instead), for aerohost --stats.
std::string stage_times_text(const aerostab_instance& inst) {
    char b[256];
    if (inst.rendering_timed) {
        std::snprintf(b, sizeof b, "frames=%lld warp=%.1f", static_cast<long long>(inst.rendered), inst.warp_ms);
    } else {
        const StageTimes& t = inst.analysis_times;
        std::snprintf(b, sizeof b,
                      "frames=%lld prepare=%.1f features=%.1f matching=%.1f ransac=%.1f detection=%.1f fallbacks=%lld",
                      static_cast<long long>(t.frames), t.prepare, t.features, t.matching, t.ransac, t.detection,
                      static_cast<long long>(t.fallbacks));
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

}  // namespace

const char* api_version_string() { return kVersion; }

aerostab_instance* api_create() {
    try {
        auto* inst = new aerostab_instance;
        add_live(inst);
        return inst;
    } catch (...) {
        thread_error() = "out of memory";
        return nullptr;
    }
}

void api_destroy(aerostab_instance* inst) {
    if (!inst) return;
    if (!remove_live(inst)) return;  // double destroy: ignore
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
        if (std::strcmp(name, "render_delay") == 0) {
            if (inst->state != aerostab_instance::State::Rendering)
                return fail(inst, AEROSTAB_ERR_STATE, "render_delay comes after begin_render");
            text = std::to_string(inst->settings.render.border == "fill" ? inst->settings.fill.window : 0);
        }
        if (text.empty())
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

const char* api_last_error(const aerostab_instance* inst) {
    if (inst && live(inst)) return inst->error.c_str();
    return thread_error().c_str();
}

// The table (the one exported symbol hands it out).
extern const aerostab_api kApi;
const aerostab_api kApi = {
    AEROSTAB_ABI_VERSION, sizeof(aerostab_api), api_version_string, api_create,       api_destroy,
    api_param_count,      api_param_info,       api_set_param,      api_get_param,    api_begin_analysis,
    api_analyze_frame,    api_end_analysis,     api_begin_render,   api_render_frame, api_end_render,
    api_last_error,       api_get_objects,      api_supports_pixfmt, api_param_group, api_set_host_flags,
    api_find_frame,       api_add_log_comment,  api_render_push,    api_render_pull,  api_render_mask,
};

}  // namespace aerostab::plugin

extern "C" __attribute__((visibility("default"))) const aerostab_api* aerostab_get_api(uint32_t host_abi_version) {
    return host_abi_version == AEROSTAB_ABI_VERSION ? &aerostab::plugin::kApi : nullptr;
}
