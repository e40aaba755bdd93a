// progress.hpp — the progress line on stderr ("pass 1/2  frame N/T  F fps
// ETA m:ss"), redrawn at most every 250 ms, when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdint>

namespace aerohost {

class Progress {
public:
    // total <= 0: unknown (no "/T" and no ETA).
    Progress(bool enabled, int pass, int64_t total);
    void tick(int64_t n);
    void done(int64_t n);  // once; later calls do nothing

private:
    using Clock = std::chrono::steady_clock;
    void draw(int64_t n, Clock::time_point now);
    bool enabled_;
    int pass_;
    int64_t total_;
    Clock::time_point start_, last_;
    int shown_ = 0;
    bool finished_ = false;
};

}  // namespace aerohost
