// fuzz_analysis_log — aerostab::parse_log (core/src/analysis_log.cpp), the pass-1
// log that pass 2, aerohost and the frei0r filter read from disk.
// Contract: returns a log or throws LogError; a log it returns is consistent
// (frames[i].index == i, positive size, ...) and survives
// format_log -> parse_log unchanged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "aerostab/analysis_log.hpp"
#include "fuzz_util.hpp"

using namespace aerostab;

namespace {

bool same(const AnalysisLog& a, const AnalysisLog& b) {
    return a.width == b.width && a.height == b.height && a.fps_num == b.fps_num && a.fps_den == b.fps_den &&
           a.analysis_width == b.analysis_width && a.analysis_height == b.analysis_height && a.params == b.params &&
           a.frames == b.frames;
}

void check_invariants(const AnalysisLog& log) {
    if (log.width <= 0 || log.height <= 0) fuzz::finding("parse_log accepted a non-positive frame size");
    if (log.fps_den <= 0 || log.fps_num < 0) fuzz::finding("parse_log accepted a bad fps");
    for (size_t i = 0; i < log.frames.size(); ++i) {
        const FrameRecord& f = log.frames[i];
        if (f.index != static_cast<int64_t>(i)) fuzz::finding("parse_log: frames[i].index != i");
        if (!(f.scale > 0.0)) fuzz::finding("parse_log accepted a non-positive scale");
        if (f.inliers < 0 || f.inliers > f.matches) fuzz::finding("parse_log accepted inliers > matches");
        if (!(f.confidence >= 0.0 && f.confidence <= 1.0)) fuzz::finding("parse_log accepted a confidence outside 0..1");
        for (const ObjectRecord& o : f.objects)
            if (o.track_id < 1 || !(o.w > 0.0) || !(o.h > 0.0)) fuzz::finding("parse_log accepted a bad object");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    AnalysisLog log;
    try {
        log = parse_log(text);
    } catch (const LogError&) {
        return 0;  // the documented refusal
    } catch (const std::exception& e) {
        fuzz::unexpected("parse_log", e);
    }
    check_invariants(log);
    const std::string again = format_log(log);
    AnalysisLog back;
    try {
        back = parse_log(again);
    } catch (const std::exception& e) {
        fuzz::finding(std::string("parse_log rejects format_log of a log it accepted: ") + e.what() + "\n" + again);
    }
    if (!same(log, back)) fuzz::finding("parse_log(format_log(parse_log(x))) differs from parse_log(x)\n" + again);
    if (format_log(back) != again) fuzz::finding("format_log is not stable over a round trip");
    return 0;
}
