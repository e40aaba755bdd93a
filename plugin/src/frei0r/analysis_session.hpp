// analysis_session.hpp — pass 1: one shared analysis per log path.
//
// MLT makes one instance per worker thread (real_time=-N) and splits the
// frames between them; each worker takes the frames in time order, so each
// instance's times only grow. All pass-1 instances with the same log path
// feed one Session through a reorder buffer keyed by time: a frame is
// analysed once every instance has delivered a frame at least as late (none
// can still bring an earlier one), so the log is the same as with
// real_time=-1 however the threads are scheduled (the first 32 frames are
// held 16 deep, for the threads not seen yet). Only if the buffer reaches its
// cap (64 frames, fewer above 1 GiB) is the earliest frame analysed anyway; a
// frame that then arrives late is dropped, counted, and reported on stderr
// and in the log. The log is written when the last instance leaves.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "aerostab_plugin.h"

namespace aerostab::frei0r {

class Session {
public:
    Session(std::string path, int w, int h) : path_(std::move(path)), width_(w), height_(h) {}

    // `who` is the host instance feeding frames (one per MLT worker thread).
    void attach(const void* who);
    // Detaches; the last one out flushes and writes the log.
    void detach(const void* who);
    // Writes the log now (f0r_deinit with instances still alive).
    void finish();
    bool finished();
    void offer(const void* who, double time, const uint8_t* rgba, int w, int h);

private:
    bool take_time_locked(const void* who, double& time);
    size_t min_hold() const;
    size_t cap() const;
    size_t frame_bytes() const;
    void release_locked();
    bool start_locked();
    void push_front_locked();
    void fail_locked(const std::string& why);
    void finish_locked();
    void add_notes_locked();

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
    bool counted_ = false;   // the host gives no usable times: frames numbered by arrival
    double last_pushed_ = 0.0;
};

// The live session of `path` (a new one if none or finished), `who` attached.
std::shared_ptr<Session> join_session(const std::string& path, int w, int h, const void* who);
// Detaches `who` and drops finished sessions; s becomes empty.
void leave_session(std::shared_ptr<Session>& s, const void* who);
// Writes every open session's log (the host is about to unload the filter).
void finish_all_sessions();

}  // namespace aerostab::frei0r
