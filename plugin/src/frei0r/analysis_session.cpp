#include "analysis_session.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "abi.hpp"
#include "aerostab_common/paths.hpp"
#include "frame_time.hpp"
#include "instance.hpp"
#include "messages.hpp"
#include "params.hpp"

namespace aerostab::frei0r {

void Session::attach(const void* who) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++attached_;
    max_attached_ = std::max(max_attached_, attached_);
    feeders_.emplace(who, -HUGE_VAL);  // has delivered nothing yet
}

void Session::detach(const void* who) {
    std::lock_guard<std::mutex> lock(mutex_);
    feeders_.erase(who);  // it brings no more frames: what waited for it may go
    if (--attached_ == 0) finish_locked();
    else release_locked();
}

void Session::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    finish_locked();
}

bool Session::finished() {
    std::lock_guard<std::mutex> lock(mutex_);
    return finished_;
}

void Session::offer(const void* who, double time, const uint8_t* rgba, int w, int h) {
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
        counted_ = !usable_time(time);  // the first frame decides how the log's times count
        if (!start_locked()) return;
    }
    if (!take_time_locked(who, time)) return;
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

// The frame's time in the log (the host's, or its arrival number); false
// when it has none although the first frame had one.
bool Session::take_time_locked(const void* who, double& time) {
    if (counted_) {
        time = static_cast<double>(arrived_);
    } else if (!usable_time(time)) {
        ++late_;
        report("notime:" + path_, "pass 1 of " + path_ + ": a frame came without a usable time (" + num_text(time) +
                                      ") after frames with one; it is left out of the log");
        return false;
    }
    ++arrived_;
    // This instance will bring no frame before `time` from now on.
    if (auto f = feeders_.find(who); f != feeders_.end()) f->second = std::max(f->second, time);
    return true;
}

// Frames always held back. More at the start: MLT's threads start their
// first frames at once, and an instance not yet seen cannot be waited for
// (16 frames, at most 256 MiB of them, until twice that many are analysed).
size_t Session::min_hold() const {
    const size_t start = std::clamp<size_t>((size_t(256) << 20) / frame_bytes(), 2, 16);
    return pushed_ < static_cast<int64_t>(2 * start) ? start : 2;
}

// The most frames held: 64, and no more than 1 GiB of them.
size_t Session::cap() const { return std::clamp<size_t>((size_t(1) << 30) / frame_bytes(), 8, 64); }

size_t Session::frame_bytes() const { return std::max<size_t>(static_cast<size_t>(width_) * height_ * 4, 1); }

// Analyses, in time order, every held frame that no instance can still
// precede: each one has delivered a frame at least as late.
void Session::release_locked() {
    while (!failed_ && pending_.size() > min_hold()) {
        const double front = pending_.begin()->first;
        const bool safe =
            std::all_of(feeders_.begin(), feeders_.end(), [&](const auto& f) { return f.second >= front; });
        if (!safe && pending_.size() <= cap()) break;
        push_front_locked();
    }
}

bool Session::start_locked() {
    started_ = true;
    const std::string dir = aerostab_common::dir_name(path_);
    if (access(dir.empty() ? "." : dir.c_str(), W_OK) != 0) {
        fail_locked("cannot write the log " + path_ + ": " + std::strerror(errno));
        return false;
    }
    const aerostab_api* a = api();
    abi_ = create_instance();
    if (!abi_) {
        fail_locked("cannot create an aerostab instance");
        return false;
    }
    const aerostab_stream_info info =
        rgba_stream(width_, height_, counted_ ? AEROSTAB_TIMES_COUNTED : AEROSTAB_TIMES_HOST);
    if (a->set_param(abi_, "log", path_.c_str()) != AEROSTAB_OK ||
        a->set_param(abi_, "detect", "integrated") != AEROSTAB_OK || a->begin_analysis(abi_, &info) != AEROSTAB_OK) {
        fail_locked(std::string("pass 1 cannot start: ") + a->last_error(abi_));
        return false;
    }
    return true;
}

void Session::push_front_locked() {
    auto it = pending_.begin();
    const aerostab_frame f = rgba_frame(width_, height_, it->second.data(), pushed_, it->first);
    if (api()->analyze_frame(abi_, &f) != AEROSTAB_OK) {
        fail_locked(std::string("pass 1 failed: ") + api()->last_error(abi_));
    } else {
        ++pushed_;
        last_pushed_ = it->first;
    }
    pending_.erase(it);
}

void Session::fail_locked(const std::string& why) {
    failed_ = true;
    pending_.clear();
    report("fail1:" + path_, why + "; no log written");
}

void Session::finish_locked() {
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
    const aerostab_api* a = api();
    if (!failed_) {
        add_notes_locked();
        if (a->end_analysis(abi_) != AEROSTAB_OK) {
            report("fail1:" + path_, std::string("pass 1 wrote no log: ") + a->last_error(abi_));
        } else {
            std::string msg = "pass 1 wrote " + path_ + ": " + std::to_string(pushed_) + " frames";
            if (max_attached_ > 1) msg += " from " + std::to_string(max_attached_) + " host instances";
            if (late_ > 0)
                msg += "; " + std::to_string(late_) + " frames arrived too late and are missing (use real_time=-1)";
            report("", msg);
        }
    }
    if (abi_) a->destroy(abi_);
    abi_ = nullptr;
}

// The filter's notes in the log, for a person reading it: how the host's
// frames were fed (comments; pass 2 reads the log's `times` and fingerprints).
void Session::add_notes_locked() {
    std::vector<std::string> notes = {
        "frei0r: written by the aerostab frei0r filter. `time` is the host's frame time in the host's unit",
        "frei0r: (ffmpeg: ms; MLT: s from the filter's in-point; GStreamer: buffer time, s); pass 2 in the",
        "frei0r: same host finds each frame by its nearest time. Several host instances (MLT real_time=-N)",
        "frei0r: share one analysis that takes frames in time order, waiting for the slowest instance",
        "frei0r: while it holds at most " + std::to_string(cap()) +
            " frames; a frame later than that is dropped (counted as late below).",
    };
    if (counted_) {
        notes.push_back("frei0r: the host gave no usable frame times (ffmpeg 5.1 loses them at most frame widths): `time`");
        notes.push_back("frei0r: is the frame's arrival number, and pass 2 counts frames the same way.");
    }
    notes.push_back("frei0r: frames " + std::to_string(pushed_) + " instances " + std::to_string(max_attached_) +
                    " repeats " + std::to_string(repeats_) + " late " + std::to_string(late_) + " wrong_size " +
                    std::to_string(wrong_size_) + " most_held " + std::to_string(most_held_));
    if (late_ > 0)
        notes.push_back("frei0r: WARNING: " + std::to_string(late_) +
                        " frame(s) arrived out of order and are NOT in this log; rerun pass 1 with MLT real_time=-1");
    for (const auto& n : notes) api()->add_log_comment(abi_, n.c_str());
}

// ---------------------------------------------------------------------------
// The live sessions, by log path.

namespace {

std::mutex g_sessions_mutex;
std::map<std::string, std::shared_ptr<Session>> g_sessions;

}  // namespace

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

void finish_all_sessions() {
    std::vector<std::shared_ptr<Session>> open;
    {
        std::lock_guard<std::mutex> lock(g_sessions_mutex);
        for (auto& [path, s] : g_sessions) open.push_back(s);
    }
    for (auto& s : open) s->finish();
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

}  // namespace aerostab::frei0r
