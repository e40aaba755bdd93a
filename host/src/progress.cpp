#include "progress.hpp"

#include <algorithm>
#include <cstdio>

namespace aerohost {

Progress::Progress(bool enabled, int pass, int64_t total)
    : enabled_(enabled), pass_(pass), total_(total), start_(Clock::now()), last_(start_) {}

void Progress::tick(int64_t n) {
    if (!enabled_) return;
    auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    draw(n, now);
}

void Progress::done(int64_t n) {
    if (!enabled_ || finished_) return;
    finished_ = true;
    draw(n, Clock::now());
    std::fputc('\n', stderr);
    std::fflush(stderr);
}

void Progress::draw(int64_t n, Clock::time_point now) {
    const double secs = std::chrono::duration<double>(now - start_).count();
    const double fps = secs > 0 ? n / secs : 0.0;
    char line[160];
    int len = std::snprintf(line, sizeof line, "pass %d/2  frame %lld", pass_, (long long)n);
    if (total_ > 0) len += std::snprintf(line + len, sizeof line - len, "/%lld", (long long)total_);
    len += std::snprintf(line + len, sizeof line - len, "  %.1f fps", fps);
    if (total_ > 0 && fps > 0) {
        const long rem = long(std::max<int64_t>(0, total_ - n) / fps + 0.5);
        len += std::snprintf(line + len, sizeof line - len, "  ETA %ld:%02ld", rem / 60, rem % 60);
    }
    // blank out what a longer previous line left
    const int pad = std::max(0, shown_ - len);
    std::fprintf(stderr, "\r%s%*s", line, pad, "");
    std::fflush(stderr);
    shown_ = len;
}

}  // namespace aerohost
