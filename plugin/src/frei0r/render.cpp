#include "render.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "abi.hpp"
#include "frame_time.hpp"
#include "instance.hpp"
#include "messages.hpp"

namespace aerostab::frei0r {

FileStamp stamp_of(const std::string& path) {
    FileStamp s;
    struct stat st;
    if (::stat(path.c_str(), &st) == 0) {
        s.exists = true;
        s.dev = st.st_dev;
        s.ino = st.st_ino;
        s.size = st.st_size;
        s.mtime_ns = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    } else {
        s.error = errno;
    }
    return s;
}

Renderer::~Renderer() {
    if (abi) api()->destroy(abi);
}

namespace {

// begin_render on the log with the instance's settings; r.error says why not.
void load_render(Instance& in, const std::string& key, const AbiParams& params) {
    Renderer& r = in.render;
    const std::string& path = in.settings.filename;
    r.loaded = true;
    r.key = key;
    r.stamp = stamp_of(path);
    r.error.clear();
    r.counted = false;
    r.verified = false;
    const aerostab_api* a = api();
    if (!a) {
        r.error = "the aerostab ABI is unavailable";
        return;
    }
    if (r.abi) a->end_render(r.abi);  // re-plan: ERR_STATE when it was not rendering, which is fine
    if (path.empty()) {
        r.error = "parameter filename (the log path) is not set";
        return;
    }
    if (!r.stamp.exists) {
        r.error = "cannot read the log " + path + ": " + std::strerror(r.stamp.error) + " (run pass 1, analyze on, first)";
        return;
    }
    if (!r.abi) r.abi = create_instance();
    if (!r.abi) {
        r.error = "cannot create an aerostab instance";
        return;
    }
    aerostab_status s = a->set_param(r.abi, "log", path.c_str());
    for (const auto& [k, v] : params)
        if (s == AEROSTAB_OK) s = a->set_param(r.abi, k.c_str(), v.c_str());
    const aerostab_stream_info info = rgba_stream(in.width, in.height, AEROSTAB_TIMES_HOST);
    if (s == AEROSTAB_OK) s = a->begin_render(r.abi, &info);
    if (s != AEROSTAB_OK) {
        r.error = a->last_error(r.abi);
        return;
    }
    r.counted = read_param(r.abi, "log_times") == "counted";
    if (read_param(r.abi, "log_fingerprints") != "1")
        report("foreign:" + path, "pass 2 of " + path +
                                      ": the log was not written by this frei0r filter (aerohost's?): frames are "
                                      "matched by time alone, which is right only if this host gave the same times "
                                      "in pass 1; nothing checks that the log is from this clip");
}

// Copies the input to the output, counts it and says why once per `key`.
void unchanged(Instance& in, const uint32_t* src, uint32_t* dst, const std::string& key, const std::string& message) {
    pass_through(src, dst, in.width, in.height);
    ++in.render.unchanged;
    report(key, message);
}

// The log is not rendered from at all (the message once per reason).
void log_refused(Instance& in, const uint32_t* src, uint32_t* dst) {
    const std::string& e = in.render.error;
    unchanged(in, src, dst, "p2:" + in.settings.filename + ":" + e, "pass 2: " + e + "; frames pass through unchanged");
}

// This frame is not rendered (the message once per `kind` of reason).
void frame_refused(Instance& in, const uint32_t* src, uint32_t* dst, const char* kind, const std::string& why) {
    const std::string& path = in.settings.filename;
    unchanged(in, src, dst, kind + (":" + path), "pass 2 of " + path + ": " + why + "; such frames pass through unchanged");
}

// The log frame at this time: the host's time, or its arrival number when
// pass 1 had to number frames that way; -1 (reported) when there is none.
int64_t frame_index(Instance& in, double host_time, int64_t arrival, const uint32_t* src, uint32_t* dst) {
    Renderer& r = in.render;
    double time = host_time;
    if (r.counted) {
        time = static_cast<double>(arrival);
    } else if (!usable_time(host_time)) {
        frame_refused(in, src, dst, "notime2",
                      "the host gives no usable frame time (" + num_text(host_time) + "), but the log was made with times");
        return -1;
    }
    int64_t index = -1;
    const aerostab_status s = api()->find_frame(r.abi, time, &index);
    if (s == AEROSTAB_OK) {
        F0R_TRACE("time %.17g -> log frame %lld", time, (long long)index);
        return index;
    }
    const std::string why = api()->last_error(r.abi);
    if (s == AEROSTAB_ERR_LOG) {  // the log cannot be searched by time at all
        r.error = why;
        log_refused(in, src, dst);
    } else {
        frame_refused(in, src, dst, "range", why);
    }
    return -1;
}

}  // namespace

void update_render(Instance& in, double host_time, const uint32_t* src, uint32_t* dst) {
    Renderer& r = in.render;
    const int64_t arrival = r.arrivals++;
    const AbiParams params = to_abi(in.settings);
    std::string key = in.settings.filename;
    for (const auto& [k, v] : params) key += "|" + k + "=" + v;
    if (!r.loaded || key != r.key || !(stamp_of(in.settings.filename) == r.stamp)) {
        F0R_TRACE("pass 2 (re)plans: %s", key.c_str());
        load_render(in, key, params);
    }
    const int w = in.width, h = in.height;
    if (!r.error.empty()) {
        log_refused(in, src, dst);
        return;
    }
    const int64_t index = frame_index(in, host_time, arrival, src, dst);
    if (index < 0) return;
    const uint8_t* in_bytes = reinterpret_cast<const uint8_t*>(src);
    if (src == dst) {  // in-place host: the ABI wants separate buffers
        r.scratch.assign(in_bytes, in_bytes + static_cast<size_t>(w) * h * 4);
        in_bytes = r.scratch.data();
    }
    const double time = r.counted ? static_cast<double>(arrival) : host_time;
    const aerostab_frame fin = rgba_frame(w, h, in_bytes, index, time);
    aerostab_frame fout = rgba_frame(w, h, reinterpret_cast<const uint8_t*>(dst), index, time);
    const aerostab_status s = api()->render_frame(r.abi, &fin, &fout);
    if (s == AEROSTAB_OK) {
        r.verified = true;
        ++r.rendered;
        return;
    }
    // The plugin leaves `out` with the input (or untouched): make sure.
    if (src == dst) std::memcpy(dst, r.scratch.data(), r.scratch.size());
    const std::string why = api()->last_error(r.abi);
    if (s == AEROSTAB_ERR_WRONG_FRAME && !r.verified) {
        // The first frame decides for the clip (the plugin refuses the rest
        // too): a log from another clip must not stabilize the frames that
        // happen to look alike.
        r.error = why;
        log_refused(in, src, dst);
    } else {
        frame_refused(in, src, dst, s == AEROSTAB_ERR_WRONG_FRAME ? "sig" : "render", why);
    }
}

}  // namespace aerostab::frei0r
