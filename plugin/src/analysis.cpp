// analysis.cpp — pass 1 through the ABI: begin_analysis, analyze_frame,
// end_analysis (writes the log), add_log_comment and the analysis summary.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <opencv2/imgproc.hpp>
#include "aerostab_common/atomic_file.hpp"
#include "frame_fingerprint.hpp"

#include "instance.hpp"

using namespace aerostab;

namespace aerostab::plugin {

namespace {

// Moves finished analyses from the analyzer into the log, in frame order.
void collect(aerostab_instance* inst, bool wait) {
    FrameAnalysis a;
    while (inst->analyzer->next(a, wait)) {
        const size_t k = static_cast<size_t>(a.record.index);
        a.record.time = inst->times[k];
        a.record.fingerprint = std::move(inst->fingerprints[k]);
        inst->log.frames.push_back(a.record);
    }
}

// What pass 2 checks a log against: how the times count and the frames' fingerprints.
void record_stale_check_fields(AnalysisLog& log, const aerostab_stream_info& si) {
    PixelLayout p;
    pixel_layout(si.pixfmt, p);
    log.times = si.times == AEROSTAB_TIMES_COUNTED ? LogTimes::Counted : LogTimes::Host;
    log.fingerprints = FingerprintGrid{plugin::kFingerprintCols, plugin::kFingerprintRows, plugin::fingerprint_source(p.planar)};
}

}  // namespace

// One line on what pass 1 found: how many frames could not be measured and
// why, the scene cuts, the tracks (aerohost prints it).
std::string analysis_summary(const AnalysisLog& log) {
    int64_t failed = 0, blank = 0, large = 0, bridged = 0, cuts = 0;
    std::set<int> tracks;
    for (const auto& f : log.frames) {
        failed += (f.flags & kFlagFailed) != 0;
        blank += (f.flags & kFlagBlank) != 0;
        large += (f.flags & kFlagLarge) != 0;
        bridged += (f.flags & kFlagBridge) != 0;
        cuts += (f.flags & kFlagCut) != 0;
        for (const auto& o : f.objects) tracks.insert(o.track_id);
    }
    std::string s = std::to_string(log.frames.size()) + " frames";
    if (failed) {
        s += "; " + std::to_string(failed) + " without an estimate, interpolated";
        std::string why;
        if (blank) why += std::to_string(blank) + " without texture";
        if (large) why += (why.empty() ? "" : ", ") + std::to_string(large) + " with too large a motion";
        if (!why.empty()) s += " (" + why + ")";
    }
    if (bridged) s += "; " + std::to_string(bridged) + " matched across blank frames";
    if (cuts) s += "; " + std::to_string(cuts) + (cuts == 1 ? " scene cut" : " scene cuts") + " (the path restarts)";
    if (!tracks.empty())
        s += "; " + std::to_string(tracks.size()) + (tracks.size() == 1 ? " moving-object track" : " moving-object tracks");
    return s;
}

aerostab_status api_begin_analysis(aerostab_instance* inst, const aerostab_stream_info* info) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Idle)
            return fail(inst, AEROSTAB_ERR_STATE, "begin_analysis during another pass");
        aerostab_stream_info si;
        if (aerostab_status s = check_info(inst, info, si)) return s;
        if (inst->settings.log.empty())
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "parameter 'log' (the log path) is not set");
        const AnalysisParams ap = inst->settings.analysis_params();
        try {
            inst->analyzer = std::make_unique<Analyzer>(ap, cv::Size(info->width, info->height));
        } catch (const std::invalid_argument& e) {
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
        }
        inst->info = si;
        set_planes(inst);
        inst->queued = 0;
        inst->times.clear();
        inst->fingerprints.clear();
        inst->log = AnalysisLog{};
        inst->log.width = info->width;
        inst->log.height = info->height;
        inst->log.fps_num = info->fps_num;
        inst->log.fps_den = info->fps_den > 0 ? info->fps_den : 1;
        inst->log.analysis_width = inst->analyzer->analysis_size().width;
        inst->log.analysis_height = inst->analyzer->analysis_size().height;
        inst->log.params = plugin::analysis_settings(inst->settings);
        record_stale_check_fields(inst->log, si);
        inst->have_log = false;
        if (info->frame_count > 0) inst->log.frames.reserve(static_cast<size_t>(info->frame_count));
        inst->state = aerostab_instance::State::Analyzing;
        return AEROSTAB_OK;
    });
}

aerostab_status api_analyze_frame(aerostab_instance* inst, const aerostab_frame* frame) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "analyze_frame outside begin_analysis/end_analysis");
        if (aerostab_status s = check_frame(inst, frame, "input")) return s;
        if (frame->index != inst->queued)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                        "frames must be analysed in order: got index " + std::to_string(frame->index) + ", expected " +
                            std::to_string(inst->queued));
        if (inst->planes.empty()) {
            inst->analyzer->push(wrap(frame));
        } else {
            // Y is the grey image: no colour conversion (levels only, see luma_to_grey).
            const cv::Mat y = wrap_planes(inst, frame)[0];
            inst->analyzer->push_luma(y, inst->full_range, inst->planes[0].bits);
        }
        inst->times.push_back(frame->timestamp);
        inst->fingerprints.push_back(fingerprint_of(inst, frame));
        ++inst->queued;
        collect(inst, false);
        return AEROSTAB_OK;
    });
}

aerostab_status api_end_analysis(aerostab_instance* inst) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "end_analysis without begin_analysis");
        inst->state = aerostab_instance::State::Idle;
        collect(inst, true);
        if (inst->analyzer && !inst->log.frames.empty()) {
            auto objects = inst->analyzer->finish_objects(static_cast<int64_t>(inst->log.frames.size()));
            for (size_t k = 0; k < objects.size(); ++k) inst->log.frames[k].objects = std::move(objects[k]);
        }
        if (inst->analyzer) inst->analysis_times = inst->analyzer->stage_times();
        inst->rendering_timed = false;
        inst->analyzer.reset();
        inst->have_log = !inst->log.frames.empty();
        inst->query_plan.reset();
        if (inst->log.frames.empty()) return fail(inst, AEROSTAB_ERR_STATE, "no frame was analysed; no log written");
        const std::string path = inst->settings.log;
        std::string why;
        // Beside the target and renamed, so a failed write never leaves a log that
        // looks complete; in pieces, so a long clip's text never exists whole.
        const auto produce = [&](const aerostab_common::PieceSink& sink) { return write_log(inst->log, sink); };
        if (!aerostab_common::write_file_atomically(path, produce, why))
            return fail(inst, AEROSTAB_ERR_IO, "cannot write log " + path + ": " + why);
        return AEROSTAB_OK;
    });
}

aerostab_status api_add_log_comment(aerostab_instance* inst, const char* text) {
    return guarded(inst, [&] {
        if (!text) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL comment");
        if (inst->state != aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "add_log_comment outside begin_analysis/end_analysis");
        const std::string line = text;
        if (line.find_first_of("\r\n") != std::string::npos)
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, "a log comment is one line (no CR or LF)");
        inst->log.comments.push_back(line);
        return AEROSTAB_OK;
    });
}

}  // namespace aerostab::plugin
