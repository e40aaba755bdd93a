// frei0r_adapter.cpp — aerostab as a frei0r filter (ffmpeg -vf frei0r, MLT:
// melt/Kdenlive/Shotcut, GStreamer frei0r-filter-*), a thin layer over the C
// ABI of aerostab_plugin.h (aerostab_get_api() of the same .so). See
// docs/frei0r.md for the user side; the host facts it relies on are:
//
//  * frei0r has no "end of stream" and no frame index: f0r_update gets a
//    time only (ffmpeg: milliseconds; MLT: seconds from the filter's in-point;
//    GStreamer: buffer PTS in seconds). Pass 1 therefore numbers frames in
//    the order of their times, records each frame's time in the log (the
//    log's `time` column, in the host's own unit) and writes the log when the
//    last instance analysing into it is destroyed (or analyze is switched
//    off). Pass 2 maps a time to the log frame with the nearest recorded
//    time: both passes come from the same host, so the unit does not matter.
//  * Hosts construct instances only to read defaults (MLT -query at 720x576,
//    GStreamer's registry scan at 640x480): f0r_construct and f0r_destruct of
//    an instance that saw no frame touch no file.
//  * MLT makes one instance per worker thread (real_time=-N) and splits the
//    frames between them; each worker takes the frames in time order, so
//    each instance's times only grow. All pass-1 instances with the same log
//    path feed one shared analysis through a reorder buffer keyed by time: a
//    frame is analysed once every instance has delivered a frame at least as
//    late (none can still bring an earlier one), so the log is the same as
//    with real_time=-1 however the threads are scheduled (the first 32
//    frames are held 16 deep, for the threads not seen yet). Only if the buffer
//    reaches its cap (64 frames, fewer above 1 GiB) is the earliest frame
//    analysed anyway; a frame that then arrives late is dropped, counted, and
//    reported on stderr and in the log.
//  * Hosts set every parameter before every frame and render frames again
//    (MLT repeats the last frame): a repeated time in pass 1 is ignored, in
//    pass 2 it renders the same log frame again; pass 2 re-plans only when a
//    render setting, the log path or the log file itself changed.
//  * Pass 2 never draws garbage: a missing or unreadable log, a log for
//    another frame size, a time outside the log's frames, or a frame that
//    does not look like the one analysed at that time (an 8x6 luma
//    fingerprint per frame that pass 1 appends to the log as `# frei0r-sig`
//    comment lines) gives the input frame unchanged and one stderr message.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <pthread.h>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

// frei0r.h has no extern "C" of its own; its functions are the module's exports.
#pragma GCC visibility push(default)
extern "C" {
#include <frei0r.h>
}
#pragma GCC visibility pop

#include "aerostab/analysis_log.hpp"
#include "aerostab_plugin.h"

namespace {

// ---------------------------------------------------------------------------
// Parameters, in the order the short ffmpeg form `frei0r=aerostab:P0|P1|...`
// relies on. Doubles are 0..1 (GStreamer clamps them to that range); the
// mapping to the ABI's values is in to_abi().

enum ParamIndex { kAnalyze, kFilename, kSmoothing, kBorder, kZoom, kMaxZoom, kSmoother, kDrawTracks, kParamCount };

const f0r_param_info_t kParamInfo[kParamCount] = {
    {"analyze", F0R_PARAM_BOOL,
     "on: pass 1, analyse the clip and write the log when the clip ends (frames pass through unchanged); "
     "off: pass 2, render from the log"},
    {"filename", F0R_PARAM_STRING, "analysis log path (written by pass 1, read by pass 2)"},
    {"smoothing", F0R_PARAM_DOUBLE, "smoothing radius: value x 100 frames (default 0.15 = 15 frames)"},
    {"border", F0R_PARAM_DOUBLE, "border mode: 0 crop (zoom in so no border shows), 0.5 black, 1 replicate edge"},
    {"zoom", F0R_PARAM_DOUBLE, "zoom: 0 automatic (with border crop), else a fixed zoom of 1 + value"},
    {"max_zoom", F0R_PARAM_DOUBLE, "largest automatic zoom: 1 + value (default 0.1 = 1.1)"},
    {"smoother", F0R_PARAM_DOUBLE, "path smoother: 0 gaussian, 0.5 median, 1 median+gaussian"},
    {"draw_tracks", F0R_PARAM_BOOL, "pass 2: draw the tracked moving objects (red boxes and ids) on the output"},
};

struct Settings {
    double analyze = 1.0;  // frei0r bool: >= 0.5 is on
    std::string filename;
    double smoothing = 0.15, border = 0.0, zoom = 0.0, max_zoom = 0.1, smoother = 0.0;
    double draw_tracks = 0.0;  // frei0r bool
};

// The ABI parameters of pass 2 (name, text value), from the frei0r doubles.
using AbiParams = std::vector<std::pair<std::string, std::string>>;

double clamp01(double v) { return std::isfinite(v) ? std::min(1.0, std::max(0.0, v)) : 0.0; }

std::string num_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);  // locale-independent, unlike printf
    return std::string(buf, r.ptr);
}

const char* choice3(double v, const char* a, const char* b, const char* c) {
    const long i = std::lround(clamp01(v) * 2.0);
    return i == 0 ? a : i == 1 ? b : c;
}

AbiParams to_abi(const Settings& s) {
    const double zoom = clamp01(s.zoom);
    return {
        {"smoothing", std::to_string(std::lround(clamp01(s.smoothing) * 100.0))},
        {"border", choice3(s.border, "crop", "black", "replicate")},
        {"zoom", zoom > 0.0 ? num_text(1.0 + zoom) : std::string("0")},
        {"max_zoom", num_text(1.0 + clamp01(s.max_zoom))},
        {"smoother", choice3(s.smoother, "gaussian", "median", "median+gaussian")},
        {"draw_tracks", s.draw_tracks >= 0.5 ? "1" : "0"},
    };
}

// ---------------------------------------------------------------------------
// Messages: frei0r has no error channel, so stderr, each distinct key once per
// process (MLT runs several instances; hosts call update for every frame).

std::mutex g_report_mutex;
std::set<std::string> g_reported;

void report(const std::string& key, const std::string& message) {
    std::lock_guard<std::mutex> lock(g_report_mutex);
    if (!key.empty() && !g_reported.insert(key).second) return;
    std::fprintf(stderr, "aerostab (frei0r): %s\n", message.c_str());
    std::fflush(stderr);
}

// AEROSTAB_FREI0R_TRACE=1 prints every host call (to check a host's behaviour).
bool tracing() {
    static const bool on = [] {
        const char* v = std::getenv("AEROSTAB_FREI0R_TRACE");
        return v && *v && std::strcmp(v, "0") != 0;
    }();
    return on;
}
#define F0R_TRACE(...)                                          \
    do {                                                        \
        if (tracing()) {                                        \
            std::lock_guard<std::mutex> trace_lock(g_report_mutex); \
            std::fprintf(stderr, "aerostab (frei0r) trace: " __VA_ARGS__); \
            std::fputc('\n', stderr);                          \
        }                                                       \
    } while (0)

const aerostab_api* api() {
    static const aerostab_api* const a = aerostab_get_api(AEROSTAB_ABI_VERSION);
    return a;
}

// ---------------------------------------------------------------------------
// Frame fingerprint: mean luma of an 8x6 grid of blocks (96 hex digits a frame). Pass 1 stores it per
// frame; pass 2 compares, so a log from another clip (or a moved in-point) is
// caught on its first frame instead of stabilizing with someone else's path.

constexpr int kSigW = 8, kSigH = 6;
using Signature = std::array<uint8_t, kSigW * kSigH>;
// Mean absolute difference (8-bit levels) above which a frame is not the one
// analysed. The same host decodes the same file identically (difference 0);
// see docs/frei0r.md for the figures this was set from.
constexpr double kSigTolerance = 4.0;

Signature signature(const uint8_t* rgba, int w, int h) {
    std::array<uint64_t, kSigW * kSigH> sum{};
    std::array<uint32_t, kSigW * kSigH> count{};
    std::vector<int> column(static_cast<size_t>(w));
    for (int x = 0; x < w; ++x) column[static_cast<size_t>(x)] = x * kSigW / w;
    for (int y = 0; y < h; ++y) {
        const int row = (y * kSigH / h) * kSigW;
        const uint8_t* p = rgba + static_cast<size_t>(y) * w * 4;
        for (int x = 0; x < w; ++x, p += 4) {
            const int cell = row + column[static_cast<size_t>(x)];
            sum[cell] += (77u * p[0] + 150u * p[1] + 29u * p[2]) >> 8;
            ++count[cell];
        }
    }
    Signature s{};
    for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<uint8_t>(count[i] ? (sum[i] + count[i] / 2) / count[i] : 0);
    return s;
}

double sig_distance(const Signature& a, const Signature& b) {
    int d = 0;
    for (size_t i = 0; i < a.size(); ++i) d += std::abs(int(a[i]) - int(b[i]));
    return double(d) / double(a.size());
}

std::string sig_hex(const Signature& s) {
    static const char* const kHex = "0123456789abcdef";
    std::string out;
    out.reserve(s.size() * 2);
    for (uint8_t v : s) {
        out += kHex[v >> 4];
        out += kHex[v & 15];
    }
    return out;
}

bool parse_sig_hex(std::string_view t, Signature& s) {
    if (t.size() != s.size() * 2) return false;
    auto nib = [](char c) { return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1; };
    for (size_t i = 0; i < s.size(); ++i) {
        const int hi = nib(t[2 * i]), lo = nib(t[2 * i + 1]);
        if (hi < 0 || lo < 0) return false;
        s[i] = static_cast<uint8_t>(hi * 16 + lo);
    }
    return true;
}

bool read_file(const std::string& path, std::string& text) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
    return !in.bad();
}

bool write_file_atomic(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp-f0r-" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) return false;
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        out.flush();
        if (!out) {
            std::remove(tmp.c_str());
            return false;
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

std::string dir_of(const std::string& path) {
    const size_t slash = path.rfind('/');
    return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

// Two times are the same frame when they differ by less than this (the host's
// unit: ms or s; real frame intervals are >= 1e-3 s even at 1000 fps).
bool same_time(double a, double b) { return std::fabs(a - b) <= 1e-7 * std::max(1.0, std::fabs(a)); }

// A time a host could mean. ffmpeg 5.1's vf_frei0r passes AV_NOPTS_VALUE x
// time base x 1000 (about -3e20) for every frame whose row padding differs
// from its output buffer's, which is most widths (320, 640, 1280 and 1920
// are fine; 160, 352, 720, 854 are not); GStreamer's GST_CLOCK_TIME_NONE
// would be 1.8e10 s. Frames without a usable time are numbered in arrival
// order instead (the host then must not repeat frames, which ffmpeg does not).
bool usable_time(double t) { return std::isfinite(t) && std::fabs(t) < 1e10; }

// ---------------------------------------------------------------------------
// Pass 1: one shared analysis per log path.

class Session {
public:
    Session(std::string path, int w, int h) : path_(std::move(path)), width_(w), height_(h) {}

    // `who` is the host instance feeding frames (one per MLT worker thread).
    void attach(const void* who) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++attached_;
        max_attached_ = std::max(max_attached_, attached_);
        feeders_.emplace(who, -HUGE_VAL);  // has delivered nothing yet
    }
    // Detaches; the last one out flushes and writes the log.
    void detach(const void* who) {
        std::lock_guard<std::mutex> lock(mutex_);
        feeders_.erase(who);  // it brings no more frames: what waited for it may go
        if (--attached_ == 0) finish_locked();
        else release_locked();
    }
    // Writes the log now (f0r_deinit with instances still alive).
    void finish() {
        std::lock_guard<std::mutex> lock(mutex_);
        finish_locked();
    }
    bool finished() {
        std::lock_guard<std::mutex> lock(mutex_);
        return finished_;
    }

    void offer(const void* who, double time, const uint8_t* rgba, int w, int h) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (finished_ || failed_) return;
        if (w != width_ || h != height_) {
            ++wrong_size_;
            report("size:" + path_, "pass 1 of " + path_ + " analyses " + std::to_string(width_) + "x" +
                                        std::to_string(height_) + " frames; frames of " + std::to_string(w) + "x" +
                                        std::to_string(h) + " (another instance of the host) are ignored");
            feeders_.erase(who);  // brings nothing to wait for
            release_locked();
            return;
        }
        if (!started_) {
            if (!start_locked()) return;
            counted_ = !usable_time(time);
        }
        if (counted_) {
            time = static_cast<double>(arrived_);  // the log's time column: arrival number
        } else if (!usable_time(time)) {
            ++late_;
            report("notime:" + path_, "pass 1 of " + path_ + ": a frame came without a usable time (" +
                                          num_text(time) + ") after frames with one; it is left out of the log");
            return;
        }
        ++arrived_;
        // This instance will bring no frame before `time` from now on.
        if (auto f = feeders_.find(who); f != feeders_.end()) f->second = std::max(f->second, time);
        if ((pushed_ > 0 && same_time(time, last_pushed_)) ||
            std::any_of(pending_.begin(), pending_.end(), [&](const auto& kv) { return same_time(kv.first, time); })) {
            ++repeats_;  // the host shows a frame again: analysed once
            release_locked();
            return;
        }
        if (pushed_ > 0 && time < last_pushed_) {
            ++late_;
            report("late:" + path_,
                   "pass 1 of " + path_ + ": a frame (time " + num_text(time) +
                       ") arrived after later frames were analysed and is left out of the log; with MLT run pass 1 "
                       "with real_time=-1, and do not seek during pass 1");
            return;
        }
        pending_.emplace(time, std::vector<uint8_t>(rgba, rgba + static_cast<size_t>(w) * h * 4));
        most_held_ = std::max(most_held_, static_cast<int64_t>(pending_.size()));
        release_locked();
    }

private:
    // Frames always held back. More at the start: MLT's threads start their
    // first frames at once, and an instance not yet seen cannot be waited for
    // (16 frames, at most 256 MiB of them, until twice that many are analysed).
    size_t min_hold() const {
        const size_t start = std::clamp<size_t>((size_t(256) << 20) / frame_bytes(), 2, 16);
        return pushed_ < static_cast<int64_t>(2 * start) ? start : 2;
    }

    // The most frames held: 64, and no more than 1 GiB of them.
    size_t cap() const { return std::clamp<size_t>((size_t(1) << 30) / frame_bytes(), 8, 64); }

    size_t frame_bytes() const { return std::max<size_t>(static_cast<size_t>(width_) * height_ * 4, 1); }

    // Analyses, in time order, every held frame that no instance can still
    // precede: each one has delivered a frame at least as late.
    void release_locked() {
        while (!failed_ && pending_.size() > min_hold()) {
            const double front = pending_.begin()->first;
            const bool safe = std::all_of(feeders_.begin(), feeders_.end(),
                                          [&](const auto& f) { return f.second >= front; });
            if (!safe && pending_.size() <= cap()) break;
            push_front_locked();
        }
    }

    bool start_locked() {
        started_ = true;
        if (access(dir_of(path_).c_str(), W_OK) != 0) {
            fail_locked("cannot write the log " + path_ + ": " + std::strerror(errno));
            return false;
        }
        const aerostab_api* a = api();
        abi_ = a ? a->create() : nullptr;
        if (!abi_) {
            fail_locked("cannot create an aerostab instance");
            return false;
        }
        aerostab_stream_info info{width_, height_, AEROSTAB_PIX_RGBA32, 0, 0, -1, AEROSTAB_RANGE_LIMITED, AEROSTAB_CHROMA_LEFT};
        if (a->set_param(abi_, "log", path_.c_str()) != AEROSTAB_OK ||
            a->set_param(abi_, "detect", "integrated") != AEROSTAB_OK || a->begin_analysis(abi_, &info) != AEROSTAB_OK) {
            fail_locked(std::string("pass 1 cannot start: ") + a->last_error(abi_));
            return false;
        }
        return true;
    }

    void push_front_locked() {
        auto it = pending_.begin();
        aerostab_frame f{};
        f.width = width_;
        f.height = height_;
        f.stride = width_ * 4;
        f.pixfmt = AEROSTAB_PIX_RGBA32;
        f.data = it->second.data();
        f.index = pushed_;
        f.timestamp = it->first;
        sigs_.push_back(signature(f.data, width_, height_));
        if (api()->analyze_frame(abi_, &f) != AEROSTAB_OK) {
            fail_locked(std::string("pass 1 failed: ") + api()->last_error(abi_));
        } else {
            ++pushed_;
            last_pushed_ = it->first;
        }
        pending_.erase(it);
    }

    void fail_locked(const std::string& why) {
        failed_ = true;
        pending_.clear();
        report("fail1:" + path_, why + "; no log written");
    }

    void finish_locked() {
        if (finished_) return;
        finished_ = true;
        if (!started_) return;  // never saw a frame: touch nothing
        while (!failed_ && !pending_.empty()) push_front_locked();
        if (!failed_ && pushed_ < 2) {
            // melt renders frame 0 once with a throwaway filter to probe the
            // clip before the real run: a one-frame log is never worth
            // (over)writing, nothing can be stabilized from it.
            F0R_TRACE("pass-1 session for %s saw %lld frame(s): no log written", path_.c_str(), (long long)pushed_);
            failed_ = true;
        }
        if (failed_) {
            if (abi_) api()->destroy(abi_);
            abi_ = nullptr;
            return;
        }
        const aerostab_api* a = api();
        if (a->end_analysis(abi_) != AEROSTAB_OK) {
            report("fail1:" + path_, std::string("pass 1 wrote no log: ") + a->last_error(abi_));
        } else {
            append_notes();
        }
        a->destroy(abi_);
        abi_ = nullptr;
    }

    // Adds the adapter's comment lines to the log the ABI wrote: host notes
    // and one fingerprint per frame (parse_log skips '#' lines).
    void append_notes() {
        std::string text;
        if (!read_file(path_, text)) {
            report("fail1:" + path_, "cannot re-read the log " + path_);
            return;
        }
        std::ostringstream o;
        o << "# frei0r: written by the aerostab frei0r filter. `time` is the host's frame time in the host's unit\n"
          << "# frei0r: (ffmpeg: ms; MLT: s from the filter's in-point; GStreamer: buffer time, s); pass 2 in the\n"
          << "# frei0r: same host finds each frame by its nearest time. Several host instances (MLT real_time=-N)\n"
          << "# frei0r: share one analysis that takes frames in time order, waiting for the slowest instance\n"
          << "# frei0r: while it holds at most " << cap()
          << " frames; a frame later than that is dropped (counted as late below).\n";
        if (counted_)
            o << "# frei0r: the host gave no usable frame times (ffmpeg 5.1 loses them at most frame widths): `time`\n"
              << "# frei0r: is the frame's arrival number, and pass 2 counts frames the same way.\n";
        o
          << "# frei0r: frames " << pushed_ << " instances " << max_attached_ << " repeats " << repeats_ << " late "
          << late_ << " wrong_size " << wrong_size_ << " most_held " << most_held_ << "\n";
        if (late_ > 0)
            o << "# frei0r: WARNING: " << late_
              << " frame(s) arrived out of order and are NOT in this log; rerun pass 1 with MLT real_time=-1\n";
        o << "# frei0r-timing " << (counted_ ? "counted" : "host") << "\n";
        o << "# frei0r-sig index grid" << kSigW << "x" << kSigH << " (mean luma per block, hex)\n";
        for (size_t i = 0; i < sigs_.size(); ++i) o << "# frei0r-sig " << i << " " << sig_hex(sigs_[i]) << "\n";
        if (!write_file_atomic(path_, text + o.str())) {
            report("fail1:" + path_, "cannot rewrite the log " + path_ + " with its fingerprints");
            return;
        }
        std::string msg = "pass 1 wrote " + path_ + ": " + std::to_string(pushed_) + " frames";
        if (max_attached_ > 1) msg += " from " + std::to_string(max_attached_) + " host instances";
        if (late_ > 0) msg += "; " + std::to_string(late_) + " frames arrived too late and are missing (use real_time=-1)";
        report("", msg);
    }

    std::mutex mutex_;
    const std::string path_;
    const int width_, height_;
    int attached_ = 0, max_attached_ = 0;
    bool started_ = false, failed_ = false, finished_ = false;
    aerostab_instance* abi_ = nullptr;
    std::map<double, std::vector<uint8_t>> pending_;  // reorder buffer, by time
    std::map<const void*, double> feeders_;            // attached instance -> latest time it delivered
    int64_t pushed_ = 0, repeats_ = 0, late_ = 0, wrong_size_ = 0, arrived_ = 0;
    int64_t most_held_ = 0;  // the most frames the reorder buffer held at once (its memory)
    bool counted_ = false;  // the host gives no usable times: frames numbered by arrival
    double last_pushed_ = 0.0;
    std::vector<Signature> sigs_;
};

std::mutex g_sessions_mutex;
std::map<std::string, std::shared_ptr<Session>> g_sessions;  // live pass-1 sessions by log path

std::shared_ptr<Session> join_session(const std::string& path, int w, int h, const void* who) {
    std::lock_guard<std::mutex> lock(g_sessions_mutex);
    auto& s = g_sessions[path];
    if (!s || s->finished()) s = std::make_shared<Session>(path, w, h);
    s->attach(who);
    return s;
}

void leave_session(std::shared_ptr<Session>& s, const void* who) {
    if (!s) return;
    s->detach(who);
    {
        std::lock_guard<std::mutex> lock(g_sessions_mutex);
        for (auto it = g_sessions.begin(); it != g_sessions.end();)
            it = it->second->finished() ? g_sessions.erase(it) : std::next(it);
    }
    s.reset();
}

// ---------------------------------------------------------------------------
// Pass 2 state of one instance.

struct FileStamp {
    bool exists = false;
    int error = 0;  // errno of stat() when !exists
    dev_t dev = 0;
    ino_t ino = 0;
    off_t size = 0;
    int64_t mtime_ns = 0;
    bool operator==(const FileStamp& o) const {
        return exists == o.exists && error == o.error && dev == o.dev && ino == o.ino && size == o.size && mtime_ns == o.mtime_ns;
    }
};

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

struct Renderer {
    aerostab_instance* abi = nullptr;
    bool loaded = false;      // a load was attempted for (key, stamp)
    std::string error;        // why frames pass through unchanged ("" = ready)
    std::string key;          // log path + ABI params of the current plan
    FileStamp stamp;
    std::vector<double> times;  // log frame times
    std::vector<Signature> sigs;  // empty: the log has none (e.g. made by aerohost)
    double interval = 0.0;      // median time step of the log
    bool counted = false;       // the log numbers frames by arrival (no usable host times in pass 1)
    bool verified = false;      // the first frame rendered matched its fingerprint
    int64_t rendered = 0, unchanged = 0;
    std::vector<uint8_t> scratch;

    Renderer() = default;
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;
    ~Renderer() {
        if (abi) api()->destroy(abi);
    }
};

struct Instance {
    int width, height;
    Settings settings;
    std::string filename_buf;  // what f0r_get_param_value hands out
    std::shared_ptr<Session> session;
    std::string session_path;
    Renderer render;
    int64_t arrivals = 0;  // pass-2 frames seen, for logs that number frames by arrival
};

void load_render(Instance& in, const std::string& key, const AbiParams& params) {
    Renderer& r = in.render;
    const std::string& path = in.settings.filename;
    r.loaded = true;
    r.key = key;
    r.stamp = stamp_of(path);
    r.error.clear();
    r.times.clear();
    r.sigs.clear();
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
    std::string text;
    if (!r.stamp.exists || !read_file(path, text)) {
        r.error = "cannot read the log " + path + ": " + std::strerror(r.stamp.exists ? EIO : r.stamp.error) +
                  " (run pass 1, analyze on, first)";
        return;
    }
    aerostab::AnalysisLog log;
    try {
        log = aerostab::parse_log(text);
    } catch (const std::exception& e) {
        r.error = path + ": " + e.what();
        return;
    }
    if (log.frames.empty()) {
        r.error = path + " has no frames";
        return;
    }
    for (const auto& f : log.frames) r.times.push_back(f.time);
    for (size_t i = 1; i < r.times.size(); ++i)
        if (!(r.times[i] > r.times[i - 1])) {
            r.error = path + ": frame times are not increasing at frame " + std::to_string(i) +
                      " (a log made by another kind of host?)";
            return;
        }
    if (r.times.size() > 1) {
        std::vector<double> d;
        for (size_t i = 1; i < r.times.size(); ++i) d.push_back(r.times[i] - r.times[i - 1]);
        std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
        r.interval = d[d.size() / 2];
    } else {
        r.interval = 0.0;
    }
    // Fingerprints: "# frei0r-sig <index> <hex>", one per frame, or none.
    std::vector<Signature> sigs(log.frames.size());
    size_t found = 0;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        if (line == "# frei0r-timing counted") r.counted = true;
        if (line.rfind("# frei0r-sig ", 0) != 0) continue;
        std::istringstream t(line.substr(13));
        long long idx = -1;
        std::string hex;
        if (!(t >> idx >> hex) || idx < 0 || idx >= (long long)sigs.size()) continue;
        if (parse_sig_hex(hex, sigs[static_cast<size_t>(idx)])) ++found;
    }
    if (found == sigs.size()) r.sigs = std::move(sigs);
    if (text.find("\n# frei0r-timing ") == std::string::npos)
        report("foreign:" + path, "pass 2 of " + path +
                                      ": the log was not written by this frei0r filter (aerohost's?): frames are "
                                      "matched by time alone, which is right only if this host gave the same times "
                                      "in pass 1; nothing checks that the log is from this clip");
    if (!r.abi) r.abi = a->create();
    if (!r.abi) {
        r.error = "cannot create an aerostab instance";
        return;
    }
    aerostab_status s = a->set_param(r.abi, "log", path.c_str());
    for (const auto& [k, v] : params)
        if (s == AEROSTAB_OK) s = a->set_param(r.abi, k.c_str(), v.c_str());
    aerostab_stream_info info{in.width, in.height, AEROSTAB_PIX_RGBA32, 0, 0, -1, AEROSTAB_RANGE_LIMITED, AEROSTAB_CHROMA_LEFT};
    if (s == AEROSTAB_OK) s = a->begin_render(r.abi, &info);
    if (s != AEROSTAB_OK) r.error = a->last_error(r.abi);
}

// The log frame shown at `time`, or -1 with the reason.
int64_t frame_at(const Renderer& r, double time, std::string& why) {
    const auto& t = r.times;
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    size_t i = static_cast<size_t>(it - t.begin());
    if (i == t.size() || (i > 0 && time - t[i - 1] < t[i] - time)) --i;
    // Half a frame beyond the first or last analysed frame is outside the clip.
    const double slack = r.interval > 0.0 ? 0.5 * r.interval : 1e-6 * std::max(1.0, std::fabs(time));
    if (time < t.front() - slack || time > t.back() + slack) {
        why = "time " + num_text(time) + " is outside the log's frames (" + std::to_string(t.size()) + " frames, times " +
              num_text(t.front()) + ".." + num_text(t.back()) +
              "): the log is from another clip or range, or from another host";
        return -1;
    }
    return static_cast<int64_t>(i);
}

void pass_through(const uint32_t* in, uint32_t* out, int w, int h) {
    if (in != out) std::memcpy(out, in, static_cast<size_t>(w) * h * 4);
}

void update_render(Instance& in, double host_time, const uint32_t* src, uint32_t* dst) {
    Renderer& r = in.render;
    const int64_t arrival = in.arrivals++;
    const AbiParams params = to_abi(in.settings);
    std::string key = in.settings.filename;
    for (const auto& [k, v] : params) key += "|" + k + "=" + v;
    if (!r.loaded || key != r.key || !(stamp_of(in.settings.filename) == r.stamp)) {
        F0R_TRACE("pass 2 (re)plans: %s", key.c_str());
        load_render(in, key, params);
    }
    const int w = in.width, h = in.height;
    const std::string& path = in.settings.filename;
    if (!r.error.empty()) {
        pass_through(src, dst, w, h);
        ++r.unchanged;
        report("p2:" + path + ":" + r.error, "pass 2: " + r.error + "; frames pass through unchanged");
        return;
    }
    // The frame's time: the host's, or its arrival number when pass 1 had to
    // number frames that way.
    double time = host_time;
    if (r.counted) {
        time = static_cast<double>(arrival);
    } else if (!usable_time(host_time)) {
        pass_through(src, dst, w, h);
        ++r.unchanged;
        report("notime2:" + path, "pass 2 of " + path + ": the host gives no usable frame time (" +
                                      num_text(host_time) +
                                      "), but the log was made with times; such frames pass through unchanged");
        return;
    }
    std::string why;
    const int64_t index = frame_at(r, time, why);
    if (index >= 0 && !r.sigs.empty()) {
        const double d = sig_distance(r.sigs[static_cast<size_t>(index)],
                                      signature(reinterpret_cast<const uint8_t*>(src), w, h));
        F0R_TRACE("time %.17g: fingerprint difference to log frame %lld: %.2f", time, (long long)index, d);
        if (d > kSigTolerance) {
            why = "the frame at time " + num_text(time) + " does not look like frame " + std::to_string(index) +
                  " analysed in pass 1 (difference " + num_text(std::round(d * 10) / 10) + " levels)";
            pass_through(src, dst, w, h);
            ++r.unchanged;
            if (!r.verified) {
                // The first frame decides for the clip: a log from another clip
                // must not stabilize the frames that happen to look alike.
                r.error = why + ": the log is from another clip, or the clip's start changed; run pass 1 again";
                report("p2:" + path + ":" + r.error, "pass 2: " + r.error + "; frames pass through unchanged");
            } else {
                report("sig:" + path, "pass 2 of " + path + ": " + why + "; such frames pass through unchanged");
            }
            return;
        }
        r.verified = true;
    }
    if (index < 0) {
        pass_through(src, dst, w, h);
        ++r.unchanged;
        report("range:" + path, "pass 2 of " + path + ": " + why + "; such frames pass through unchanged");
        return;
    }
    F0R_TRACE("time %.17g -> log frame %lld", time, (long long)index);
    aerostab_frame fin{}, fout{};
    fin.width = fout.width = w;
    fin.height = fout.height = h;
    fin.stride = fout.stride = w * 4;
    fin.pixfmt = fout.pixfmt = AEROSTAB_PIX_RGBA32;
    fin.index = fout.index = index;
    fin.timestamp = fout.timestamp = time;
    const uint8_t* in_bytes = reinterpret_cast<const uint8_t*>(src);
    if (src == dst) {  // in-place host: the ABI wants separate buffers
        r.scratch.assign(in_bytes, in_bytes + static_cast<size_t>(w) * h * 4);
        in_bytes = r.scratch.data();
    }
    fin.data = const_cast<uint8_t*>(in_bytes);  // render_frame only reads `in`
    fout.data = reinterpret_cast<uint8_t*>(dst);
    if (api()->render_frame(r.abi, &fin, &fout) != AEROSTAB_OK) {
        // The ABI leaves out unchanged or copies the input; make sure.
        if (src != dst) pass_through(src, dst, w, h);
        else std::memcpy(dst, r.scratch.data(), r.scratch.size());
        ++r.unchanged;
        report("render:" + path, std::string("pass 2 of ") + path + ": " + api()->last_error(r.abi) +
                                     "; such frames pass through unchanged");
        return;
    }
    ++r.rendered;
}

void update_analyze(Instance& in, double time, const uint32_t* src, uint32_t* dst) {
    pass_through(src, dst, in.width, in.height);
    const std::string& path = in.settings.filename;
    if (in.session && in.session_path != path) leave_session(in.session, &in);  // log path changed mid-pass
    if (path.empty()) {
        report("nofile1", "pass 1: parameter filename (the log path) is not set; nothing is analysed");
        return;
    }
    if (!in.session) {
        in.session = join_session(path, in.width, in.height, &in);
        in.session_path = path;
    }
    in.session->offer(&in, time, reinterpret_cast<const uint8_t*>(src), in.width, in.height);
}

// GStreamer's frei0r element passes a live string property as char* instead of
// the char** frei0r specifies (it passes char** at construction). A real
// pointer on a 64-bit Linux host has its top 17 bits clear; 8 bytes of text of
// a path of 7 or more characters do not.
const char* string_param(f0r_param_t param) {
    if (!param) return "";
    uintptr_t word = 0;
    std::memcpy(&word, param, sizeof word);
#if UINTPTR_MAX > 0xffffffffu
    if ((word >> 47) != 0) return static_cast<const char*>(param);
#endif
    const char* s = reinterpret_cast<const char*>(word);
    return s ? s : "";
}

// ffmpeg 5.1's vf_frei0r hands over frames whose rows are padded to 64 bytes
// without telling the plugin (frei0r has no stride): at widths that are not a
// multiple of 16 every frei0r filter sees sheared frames. Nothing sensible can
// be analysed or rendered from those, so the filter says so and passes them on.
bool ffmpeg_pads_rows(int width) {
    static const bool is_ffmpeg = std::string_view(program_invocation_short_name).rfind("ffmpeg", 0) == 0;
    return is_ffmpeg && width % 16 != 0;
}

std::mutex g_init_mutex;
int g_init_count = 0;

}  // namespace

// ---------------------------------------------------------------------------
// The frei0r entry points.

extern "C" {

int f0r_init(void) {
    std::lock_guard<std::mutex> lock(g_init_mutex);
    F0R_TRACE("f0r_init (count %d)", g_init_count);
    if (!api()) return 0;
    ++g_init_count;
    return 1;
}

void f0r_deinit(void) {
    std::vector<std::shared_ptr<Session>> open;
    {
        std::lock_guard<std::mutex> lock(g_init_mutex);
        F0R_TRACE("f0r_deinit (count %d)", g_init_count);
        if (g_init_count == 0 || --g_init_count > 0) return;
        // Last deinit: a host about to unload us (MLT calls deinit before it
        // destroys its instances). Write any pass-1 log still open; the
        // instances' later f0r_destruct find their session finished.
        std::lock_guard<std::mutex> slock(g_sessions_mutex);
        for (auto& [path, s] : g_sessions) open.push_back(s);
    }
    for (auto& s : open) s->finish();
}

void f0r_get_plugin_info(f0r_plugin_info_t* info) {
    info->name = "aerostab";  // = the file's base name: MLT's service is frei0r.<file name>
    info->author = "aerostab";
    info->plugin_type = F0R_PLUGIN_TYPE_FILTER;
    info->color_model = F0R_COLOR_MODEL_RGBA8888;
    info->frei0r_version = FREI0R_MAJOR_VERSION;
    info->major_version = 0;
    info->minor_version = 1;
    info->num_params = kParamCount;
    info->explanation =
        "Two-pass video stabilizer for aerial video: pass 1 (analyze on) writes a log, pass 2 (analyze off) renders "
        "from it";
}

void f0r_get_param_info(f0r_param_info_t* info, int index) {
    if (index >= 0 && index < kParamCount) *info = kParamInfo[index];
}

f0r_instance_t f0r_construct(unsigned int width, unsigned int height) {
    // No file is touched here: hosts construct instances only to read defaults.
    if (width == 0 || height == 0 || width > 32768 || height > 32768) return nullptr;
    try {
        auto* in = new Instance;
        in->width = static_cast<int>(width);
        in->height = static_cast<int>(height);
        F0R_TRACE("f0r_construct %ux%u -> %p (thread %lx)", width, height, static_cast<void*>(in),
                  (unsigned long)pthread_self());
        return in;
    } catch (...) {
        return nullptr;
    }
}

void f0r_destruct(f0r_instance_t instance) {
    auto* in = static_cast<Instance*>(instance);
    if (!in) return;
    F0R_TRACE("f0r_destruct %p (thread %lx)", instance, (unsigned long)pthread_self());
    try {
        leave_session(in->session, in);
        const Renderer& r = in->render;
        if (r.unchanged > 0)
            report("", "pass 2 of " + in->settings.filename + ": " + std::to_string(r.rendered) + " frames stabilized, " +
                           std::to_string(r.unchanged) + " passed through unchanged (reasons above)");
    } catch (...) {
    }
    delete in;
}

void f0r_set_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !param) return;
    Settings& s = in->settings;
    const double d = index == kFilename ? 0.0 : *static_cast<const double*>(param);
    switch (index) {
        case kAnalyze: s.analyze = d; break;
        case kFilename:
            try {
                s.filename = string_param(param);
            } catch (...) {
            }
            break;
        case kSmoothing: s.smoothing = d; break;
        case kBorder: s.border = d; break;
        case kZoom: s.zoom = d; break;
        case kMaxZoom: s.max_zoom = d; break;
        case kSmoother: s.smoother = d; break;
        case kDrawTracks: s.draw_tracks = d; break;
        default: return;
    }
    if (index >= kSmoothing && !(d >= 0.0 && d <= 1.0))
        report(std::string("range:") + kParamInfo[index].name,
               std::string("parameter ") + kParamInfo[index].name + "=" + num_text(d) +
                   " is outside 0..1 and is clamped (see the parameter's help for the mapping)");
}

void f0r_get_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !param) return;
    const Settings& s = in->settings;
    auto* d = static_cast<double*>(param);
    switch (index) {
        case kAnalyze: *d = s.analyze >= 0.5 ? 1.0 : 0.0; break;
        case kFilename:
            in->filename_buf = s.filename;
            *static_cast<char**>(param) = const_cast<char*>(in->filename_buf.c_str());
            break;
        case kSmoothing: *d = s.smoothing; break;
        case kBorder: *d = s.border; break;
        case kZoom: *d = s.zoom; break;
        case kMaxZoom: *d = s.max_zoom; break;
        case kSmoother: *d = s.smoother; break;
        case kDrawTracks: *d = s.draw_tracks >= 0.5 ? 1.0 : 0.0; break;
        default: break;
    }
}

void f0r_update(f0r_instance_t instance, double time, const uint32_t* inframe, uint32_t* outframe) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !outframe) return;
    F0R_TRACE("f0r_update %p time %.17g analyze %g filename '%s' (thread %lx)", instance, time, in->settings.analyze,
              in->settings.filename.c_str(), (unsigned long)pthread_self());
    if (!inframe) {  // not a filter call; never leave the output undefined
        std::memset(outframe, 0, static_cast<size_t>(in->width) * in->height * 4);
        return;
    }
    try {
        if (ffmpeg_pads_rows(in->width)) {
            pass_through(inframe, outframe, in->width, in->height);
            report("ffmpeg-width", "ffmpeg's frei0r filter pads the rows of frames whose width is not a multiple of 16 "
                                   "(here " + std::to_string(in->width) + "), so frei0r filters see sheared frames; "
                                   "nothing is analysed or rendered: crop or scale to a width that is a multiple of 16 first, "
                                   "e.g. -vf \"crop=floor(iw/16)*16:ih,frei0r=aerostab:...\"");
            return;
        }
        if (in->settings.analyze >= 0.5) {
            update_analyze(*in, time, inframe, outframe);
        } else {
            if (in->session) leave_session(in->session, in);  // analyze switched off: pass 1 ends here
            update_render(*in, time, inframe, outframe);
        }
    } catch (const std::exception& e) {
        pass_through(inframe, outframe, in->width, in->height);
        report(std::string("exc:") + e.what(), std::string("internal error: ") + e.what() + "; frame unchanged");
    } catch (...) {
        pass_through(inframe, outframe, in->width, in->height);
        report("exc", "internal error; frame unchanged");
    }
}

void f0r_update2(f0r_instance_t instance, double time, const uint32_t* inframe1, const uint32_t* /*inframe2*/,
                 const uint32_t* /*inframe3*/, uint32_t* outframe) {
    f0r_update(instance, time, inframe1, outframe);
}

}  // extern "C"
