#include "decode_report.hpp"

#include <algorithm>
#include <cstdio>

namespace aerohost {
namespace {

// What was lost, measured against what the container promised; "" when
// nothing was (or the container does not say).
std::string loss_report(const media::VideoInfo& vi, const Decoded& d) {
    const double frame_s = vi.frame_rate.num > 0 && vi.frame_rate.den > 0 ? 1.0 / vi.frame_rate.value() : 0.04;
    const double tolerance = std::max(1.5 * frame_s, 0.05);
    const bool known_count = vi.frame_count > 0;
    const bool short_time = vi.video_duration > 0 && d.end < vi.video_duration - tolerance;
    const bool short_count = known_count && d.frames < vi.frame_count;
    char buf[256];
    if (short_time) {
        const std::string count = known_count ? std::to_string(d.frames) + " of " + std::to_string(vi.frame_count)
                                              : std::to_string(d.frames);
        std::snprintf(buf, sizeof buf, "input ends early: %s frames decoded (container says %.2f s, last frame ends at %.2f s)",
                      count.c_str(), vi.video_duration, d.end);
        return buf;
    }
    if (short_count) {
        std::snprintf(buf, sizeof buf, "%lld of %lld frames decoded: %lld could not be decoded (damaged data)",
                      (long long)d.frames, (long long)vi.frame_count, (long long)(vi.frame_count - d.frames));
        return buf;
    }
    return "";
}

}  // namespace

void Decoded::add(const media::Frame& f, const media::VideoInfo& vi) {
    ++frames;
    double dur = double(f.duration) * vi.time_base.value();
    if (dur <= 0 && vi.frame_rate.num > 0 && vi.frame_rate.den > 0) dur = 1.0 / vi.frame_rate.value();
    end = std::max(end, double(f.pts) * vi.time_base.value() - vi.start_time + dur);
}

void report_loss(const Options& o, const media::VideoInfo& vi, const Decoded& d) {
    const std::string loss = loss_report(vi, d);
    if (!o.quiet && !loss.empty()) std::fprintf(stderr, "aerohost: warning: %s: %s\n", o.input.c_str(), loss.c_str());
}

void report_warnings(const Options& o, const std::vector<std::string>& w, int pass) {
    if (o.quiet || w.empty()) return;
    const size_t shown = std::min<size_t>(w.size(), 10);
    for (size_t i = 0; i < shown; ++i)
        std::fprintf(stderr, "aerohost: warning (pass %d): %s: %s\n", pass, o.input.c_str(), w[i].c_str());
    if (w.size() > shown)
        std::fprintf(stderr, "aerohost: warning (pass %d): %s: %zu more warnings\n", pass, o.input.c_str(),
                     w.size() - shown);
}

}  // namespace aerohost
