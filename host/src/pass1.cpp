#include "pass1.hpp"

#include "abi_frames.hpp"
#include "failure.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "stage_stats.hpp"

#include <unistd.h>

#include <cstdio>

namespace aerohost {

Decoded run_pass1(const Options& o, const Instance& inst, media::VideoReader& reader) {
    const aerostab_api& api = inst.api();
    const media::VideoInfo& vi = reader.info();
    const aerostab_stream_info si = stream_info(reader, vi.frame_count > 0 ? vi.frame_count : -1);
    inst.check(api.begin_analysis(inst.get(), &si), "begin_analysis");

    Progress progress(!o.quiet && isatty(2), 1, si.frame_count);
    media::Frame f;
    Decoded d;
    StageTimes times;
    int64_t first_pts = 0;
    try {
        for (;;) {
            auto t0 = StageTimes::Clock::now();
            if (!reader.read(f)) {
                times.decode += StageTimes::since(t0);
                break;
            }
            times.decode += StageTimes::since(t0);
            check_interrupted();
            if (d.frames == 0) first_pts = f.pts;
            aerostab_frame af = make_frame(f, first_pts, vi);
            t0 = StageTimes::Clock::now();
            const aerostab_status st = api.analyze_frame(inst.get(), &af);
            times.plugin += StageTimes::since(t0);
            inst.check(st, "analyze_frame (frame " + std::to_string(d.frames) + ")");
            d.add(f, vi);
            progress.tick(d.frames);
        }
    } catch (const media::Error& e) {
        progress.done(d.frames);
        runtime_error(e.what());
    } catch (const Failure&) {
        progress.done(d.frames);
        throw;
    }
    progress.done(d.frames);
    check_interrupted();
    if (d.frames == 0) runtime_error("no frame could be decoded from '" + o.input + "'");
    inst.check(api.end_analysis(inst.get()), "end_analysis");
    if (o.stats) {
        times.convert = reader.convert_seconds();
        times.decode -= times.convert;  // the reader's conversion is timed inside read()
        print_stats(1, d.frames, times, plugin_stage_times(inst));
    }
    char summary[512];
    if (!o.quiet && api.get_param(inst.get(), "analysis_summary", summary, sizeof summary) == AEROSTAB_OK)
        std::fprintf(stderr, "aerohost: pass 1: %s\n", summary);
    report_warnings(o, reader.warnings(), 1);
    report_loss(o, vi, d);
    return d;
}

}  // namespace aerohost
