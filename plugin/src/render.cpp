// render.cpp — pass 2 through the ABI: begin_render (reads the log, plans
// the path), render_frame, end_render, find_frame, and the boxes of draw_tracks.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <opencv2/imgproc.hpp>
#include "aerostab/camera_path.hpp"
#include "aerostab/neighbour_fill.hpp"
#include "frame_fingerprint.hpp"
#include "number_text.hpp"
#include "path_csv.hpp"
#include "aerostab_common/atomic_file.hpp"

#include "instance.hpp"

using namespace aerostab;

namespace aerostab::plugin {

namespace {

// Boxes with their ids in `colour`, as in the paper's figures (red).
void draw_objects(cv::Mat& dst, const std::vector<std::pair<int, cv::Rect2d>>& boxes, const cv::Scalar& red) {
    const int t = std::max(1, dst.rows / 540);
    for (const auto& [id, b] : boxes) {
        const cv::Rect r(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                         std::max(1, static_cast<int>(std::lround(b.width))), std::max(1, static_cast<int>(std::lround(b.height))));
        cv::rectangle(dst, r, red, t);
        cv::putText(dst, std::to_string(id), cv::Point(r.x, std::max(8 * t, r.y - 2)), cv::FONT_HERSHEY_SIMPLEX, 0.35 * t,
                    red, 1, cv::LINE_AA);
    }
}

// The same boxes on a planar frame: drawn once into a luma-sized mask, which
// each plane takes at its own resolution (a chroma sample is painted when
// any luma pixel it stands for is), so Y and chroma stay aligned.
void draw_objects_planar(std::vector<cv::Mat>& planes, const std::vector<PlaneGeometry>& geometry, bool full_range,
                         const std::vector<std::pair<int, cv::Rect2d>>& boxes) {
    if (boxes.empty()) return;
    cv::Mat mask = cv::Mat::zeros(planes[0].size(), CV_8U);
    draw_objects(mask, boxes, cv::Scalar(255));
    // Red (R=255, G=B=0) in BT.601 Y'CbCr, 8-bit limited / full range.
    const double limited[3] = {81, 90, 240}, full[3] = {76, 85, 255};
    cv::Mat sub;
    for (size_t i = 0; i < planes.size(); ++i) {
        const PlaneGeometry& g = geometry[i];
        const double v = (full_range ? full[i] : limited[i]) * (1 << (g.bits - 8));
        if (planes[i].size() == mask.size()) {
            planes[i].setTo(cv::Scalar(v), mask);
            continue;
        }
        cv::resize(mask, sub, planes[i].size(), 0, 0, cv::INTER_AREA);
        planes[i].setTo(cv::Scalar(v), sub);
    }
}

// The stale-log check of a frame in the log (see render_frame in the header).
aerostab_status check_fingerprint(aerostab_instance* inst, const aerostab_frame* in) {
    if (!inst->check_fingerprints) return AEROSTAB_OK;
    if (!inst->stale_error.empty()) return fail(inst, AEROSTAB_ERR_WRONG_FRAME, inst->stale_error);
    const auto& logged = inst->log.frames[static_cast<size_t>(in->index)].fingerprint;
    const double d = plugin::fingerprint_distance(fingerprint_of(inst, in), logged);
    if (d <= plugin::kFingerprintTolerance) {
        inst->frame_matched = true;
        return AEROSTAB_OK;
    }
    const std::string why = "the frame at time " + plugin::number_text(in->timestamp) + " does not look like frame " +
                            std::to_string(in->index) + " analysed in pass 1 (difference " +
                            plugin::number_text(std::round(d * 10) / 10) + " levels)";
    if (inst->frame_matched) return fail(inst, AEROSTAB_ERR_WRONG_FRAME, why);
    // The first frame decides for the pass: a log from another clip must not
    // stabilize the frames that happen to look alike.
    inst->stale_error = why + ": the log is from another clip, or the clip's start changed; run pass 1 again";
    return fail(inst, AEROSTAB_ERR_WRONG_FRAME, inst->stale_error);
}


}  // namespace

aerostab_status api_begin_render(aerostab_instance* inst, const aerostab_stream_info* info) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Idle)
            return fail(inst, AEROSTAB_ERR_STATE, "begin_render during another pass");
        aerostab_stream_info si;
        if (aerostab_status s = check_info(inst, info, si)) return s;
        const std::string path = inst->settings.log;
        if (path.empty()) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "parameter 'log' (the log path) is not set");
        std::ifstream in(path, std::ios::binary);
        if (!in) return fail(inst, AEROSTAB_ERR_IO, "cannot read log " + path + ": " + std::strerror(errno));
        // A line at a time: a long clip's log text (20 MB for 10 minutes of 1080p) is never held whole.
        AnalysisLog log;
        bool frei0r_counted = false;
        try {
            LogParser parser;
            std::string line;
            while (std::getline(in, line)) {
                // The frei0r filter wrote its counting in a comment before the log had `times`.
                frei0r_counted = frei0r_counted || line == "# frei0r-timing counted";
                parser.line(line);
            }
            if (in.bad()) return fail(inst, AEROSTAB_ERR_IO, "cannot read log " + path + ": " + std::strerror(errno));
            log = parser.finish();
        } catch (const LogError& e) {
            return fail(inst, AEROSTAB_ERR_LOG, path + ": " + e.what());
        }
        if (log.times == LogTimes::Unknown && frei0r_counted) log.times = LogTimes::Counted;
        if (log.width != info->width || log.height != info->height)
            return fail(inst, AEROSTAB_ERR_LOG,
                        path + " was made for " + std::to_string(log.width) + "x" + std::to_string(log.height) +
                            " frames, this stream is " + std::to_string(info->width) + "x" +
                            std::to_string(info->height));
        if (info->frame_count >= 0 && info->frame_count != static_cast<int64_t>(log.frames.size()))
            return fail(inst, AEROSTAB_ERR_LOG,
                        path + " has " + std::to_string(log.frames.size()) + " frames, this stream has " +
                            std::to_string(info->frame_count));
        RenderPlan plan;
        try {
            plan = plan_render(log, inst->settings.render);
            if (inst->settings.render.border == "fill") check_fill_params(inst->settings.fill);
        } catch (const std::invalid_argument& e) {
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
        }
        if (const std::string& csv = inst->settings.path_csv; !csv.empty()) {
            std::string why;
            if (!aerostab_common::write_file_atomically(
                    csv, plugin::path_csv_text(plan, info->width, info->height, inst->settings.render.smoother), why))
                return fail(inst, AEROSTAB_ERR_IO, "cannot write path_csv " + csv + ": " + why);
        }
        inst->rendering_timed = true;
        inst->warp_ms = 0;
        inst->rendered = 0;
        inst->compensator = std::make_unique<Compensator>(std::move(plan),
                                                          make_border_filler(inst->settings.render.border == "fill" ? "black" : inst->settings.render.border), info->width,
                                                          info->height, inst->settings.interpolation_flag());
        inst->after.reset();
        inst->after_done = false;
        inst->after_input.clear();
        inst->after_stabilized.clear();
        inst->query_plan.reset();
        if (inst->settings.detect == "after") {
            const AnalysisParams ap = inst->settings.analysis_params();
            try {
                inst->after = std::make_unique<StabilizedObjectDetector>(
                    inst->settings.analysis.objects, cv::Size(info->width, info->height), ap.analysis_width,
                    ap.detector, ap.detector_params, ap.ratio, inst->settings.detect_registration);
            } catch (const std::invalid_argument& e) {
                return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
            }
        }
        inst->log = std::move(log);
        inst->have_log = true;
        inst->info = si;
        set_planes(inst);
        const FingerprintGrid& g = inst->log.fingerprints;
        inst->check_fingerprints = g == FingerprintGrid{plugin::kFingerprintCols, plugin::kFingerprintRows,
                                                        plugin::fingerprint_source(!inst->planes.empty())};
        inst->frame_matched = false;
        inst->stale_error.clear();
        inst->frame_times.reset();
        inst->fill.reset();
        inst->render_mode = aerostab_instance::RenderMode::None;
        inst->queue_times.clear();
        inst->push_next = inst->out_next = 0;
        inst->last_rendered = -1;
        inst->last_mask.release();
        inst->state = aerostab_instance::State::Rendering;
        return AEROSTAB_OK;
    });
}

namespace {

bool filling(const aerostab_instance* inst) { return inst->settings.render.border == "fill"; }

// What the filler knows of each frame: the plan's path, the shots, the
// measured frames, and the log's moving-object boxes (left out of the fill).
std::vector<FillFrame> fill_frames(const aerostab_instance* inst) {
    const RenderPlan& plan = inst->compensator->plan();
    const auto& frames = inst->log.frames;
    std::vector<FillFrame> f(frames.size());
    const std::vector<size_t> shots = shot_starts(frames);
    for (size_t k = 0, s = 0; k < f.size(); ++k) {
        while (s + 1 < shots.size() && shots[s + 1] <= k) ++s;
        f[k].view = plan.views[k];
        f[k].correction = plan.corrections[k];
        f[k].shot = static_cast<int>(s);
        f[k].usable = (frames[k].flags & kFlagFailed) == 0;
        for (const ObjectRecord& o : frames[k].objects) f[k].excluded.emplace_back(o.x, o.y, o.w, o.h);
    }
    return f;
}

void make_fill(aerostab_instance* inst, bool future) {
    inst->fill = std::make_unique<NeighbourFill>(inst->settings.fill, fill_frames(inst), inst->info.width,
                                                 inst->info.height, inst->planes, inst->settings.interpolation_flag(),
                                                 future);
}

// A checked frame's pixels as cv::Mat headers: its planes, or one packed image.
std::vector<cv::Mat> frame_mats(const aerostab_instance* inst, const aerostab_frame* f) {
    if (!inst->planes.empty()) return wrap_planes(inst, f);
    return {wrap(f)};
}

aerostab_status check_pair(aerostab_instance* inst, const aerostab_frame* in, const aerostab_frame* out) {
    if (aerostab_status s = check_frame(inst, in, "input")) return s;
    if (aerostab_status s = check_frame(inst, out, "output")) return s;
    for (const auto& a : spans(inst, in))
        for (const auto& b : spans(inst, out))
            if (a.first < b.second && b.first < a.second)
                return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "input and output frames overlap");
    return AEROSTAB_OK;
}

// Frame `index` into dst: warped by its correction (from src) or, with
// border=fill, composited from the ring (which holds it); then what pass 2
// does after the warp (detect=after, draw_tracks).
void render_into(aerostab_instance* inst, int64_t index, const std::vector<cv::Mat>& src, std::vector<cv::Mat>& dst) {
    const bool planar = !inst->planes.empty();
    const auto warp_start = std::chrono::steady_clock::now();
    if (inst->fill) {
        inst->fill->render(index, dst, &inst->last_mask);
    } else {
        inst->last_mask.release();
        if (planar) inst->compensator->render_planes(src, dst, inst->planes, index);
        else inst->compensator->render(src[0], dst[0], index);
    }
    inst->last_rendered = index;
    inst->warp_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - warp_start).count();
    ++inst->rendered;
    if (inst->after && !inst->after_done) {  // before anything is drawn on it
        const cv::Mat valid = inst->fill ? cv::Mat(inst->last_mask == kMaskCurrent) : cv::Mat();
        if (planar)
            inst->after->push(luma_to_grey(dst[0], inst->full_range, inst->planes[0].bits), index, valid);
        else
            inst->after->push(dst[0], index, valid);
    }
    if (inst->settings.draw_tracks) {
        std::vector<std::pair<int, cv::Rect2d>> boxes;
        if (inst->after) {
            boxes = inst->after->current();
        } else if (inst->after_done) {
            for (const auto& o : inst->after_stabilized[static_cast<size_t>(index)])
                boxes.emplace_back(o.track_id, cv::Rect2d(o.x, o.y, o.w, o.h));
        } else {
            const Similarity& c = inst->compensator->plan().corrections[static_cast<size_t>(index)];
            for (const auto& o : inst->log.frames[static_cast<size_t>(index)].objects)
                boxes.emplace_back(o.track_id, map_box(o.x, o.y, o.w, o.h, c, inst->info.width, inst->info.height));
        }
        if (planar)
            draw_objects_planar(dst, inst->planes, inst->full_range, boxes);
        else
            draw_objects(dst[0], boxes, inst->info.pixfmt == AEROSTAB_PIX_RGBA32 ? cv::Scalar(255, 0, 0, 255) : cv::Scalar(0, 0, 255));
    }
}

// The frame's index in the log, and its fingerprint: OK, or the failure (the frame is not rendered).
aerostab_status check_in_log(aerostab_instance* inst, const aerostab_frame* in) {
    if (in->index < 0 || in->index >= inst->compensator->frame_count())
        return fail(inst, AEROSTAB_ERR_LOG,
                    "frame " + std::to_string(in->index) + " is not in the log (" +
                        std::to_string(inst->compensator->frame_count()) + " frames); passed through unchanged");
    return check_fingerprint(inst, in);
}

// What render_push and render_pull check first (produced is 0 from here on).
aerostab_status check_queued_call(aerostab_instance* inst, int32_t* produced, const std::string& call) {
    if (!produced) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL produced");
    *produced = 0;
    if (inst->state != aerostab_instance::State::Rendering)
        return fail(inst, AEROSTAB_ERR_STATE, call + " outside begin_render/end_render");
    if (inst->render_mode == aerostab_instance::RenderMode::Frame)
        return fail(inst, AEROSTAB_ERR_STATE, call + " after render_frame in the same pass");
    return AEROSTAB_OK;
}

// Renders the oldest frame held by the queue into out.
void produce(aerostab_instance* inst, aerostab_frame* out) {
    const int64_t k = inst->out_next;
    std::vector<cv::Mat> dst = frame_mats(inst, out);
    render_into(inst, k, {}, dst);
    out->index = k;
    out->timestamp = inst->queue_times.front();
    inst->queue_times.pop_front();
    ++inst->out_next;
}

}  // namespace

aerostab_status api_render_frame(aerostab_instance* inst, const aerostab_frame* in, aerostab_frame* out) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "render_frame outside begin_render/end_render");
        if (inst->render_mode == aerostab_instance::RenderMode::Queued)
            return fail(inst, AEROSTAB_ERR_STATE, "render_frame after render_push in the same pass");
        if (aerostab_status s = check_pair(inst, in, out)) return s;
        const std::vector<cv::Mat> src = frame_mats(inst, in);
        std::vector<cv::Mat> dst = frame_mats(inst, out);
        if (aerostab_status s = check_in_log(inst, in)) {
            // never garbage: a frame that cannot be rendered passes through unchanged
            for (size_t i = 0; i < src.size(); ++i) src[i].copyTo(dst[i]);
            return s;
        }
        inst->render_mode = aerostab_instance::RenderMode::Frame;
        if (filling(inst)) {  // one in, one out: the earlier frames of the window fill
            if (!inst->fill) make_fill(inst, false);
            inst->fill->push(src, in->index);
        }
        render_into(inst, in->index, src, dst);
        return AEROSTAB_OK;
    });
}

aerostab_status api_render_push(aerostab_instance* inst, const aerostab_frame* in, aerostab_frame* out,
                                int32_t* produced) {
    return guarded(inst, [&] {
        if (aerostab_status s = check_queued_call(inst, produced, "render_push")) return s;
        if (aerostab_status s = check_pair(inst, in, out)) return s;
        const bool first = inst->render_mode == aerostab_instance::RenderMode::None;
        if (!first && in->index != inst->push_next)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                        "render_push takes the frames in order: got index " + std::to_string(in->index) +
                            ", expected " + std::to_string(inst->push_next));
        if (aerostab_status s = check_in_log(inst, in)) return s;
        if (first) {
            inst->render_mode = aerostab_instance::RenderMode::Queued;
            inst->out_next = in->index;
            if (filling(inst)) make_fill(inst, true);
        }
        inst->push_next = in->index + 1;
        inst->queue_times.push_back(in->timestamp);
        if (!inst->fill) {  // no delay: the frame itself, now
            std::vector<cv::Mat> dst = frame_mats(inst, out);
            render_into(inst, in->index, frame_mats(inst, in), dst);
            out->index = in->index;
            out->timestamp = in->timestamp;
            inst->queue_times.pop_front();
            inst->out_next = in->index + 1;
            *produced = 1;
            return AEROSTAB_OK;
        }
        inst->fill->push(frame_mats(inst, in), in->index);
        if (inst->out_next + inst->fill->delay() <= in->index) {
            produce(inst, out);
            *produced = 1;
        }
        return AEROSTAB_OK;
    });
}

aerostab_status api_render_pull(aerostab_instance* inst, aerostab_frame* out, int32_t* produced) {
    return guarded(inst, [&] {
        if (aerostab_status s = check_queued_call(inst, produced, "render_pull")) return s;
        if (inst->out_next >= inst->push_next || inst->queue_times.empty()) return AEROSTAB_OK;
        if (aerostab_status s = check_frame(inst, out, "output")) return s;
        produce(inst, out);
        *produced = 1;
        return AEROSTAB_OK;
    });
}

aerostab_status api_render_mask(aerostab_instance* inst, int64_t frame, uint8_t* mask, int32_t stride) {
    return guarded(inst, [&] {
        if (!mask) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL mask");
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "render_mask outside begin_render/end_render");
        if (stride < inst->info.width) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "mask stride is smaller than a row");
        if (inst->last_rendered < 0 || frame != inst->last_rendered)
            return fail(inst, AEROSTAB_ERR_STATE,
                        "render_mask gives the frame rendered last (" +
                            (inst->last_rendered < 0 ? std::string("none yet") : std::to_string(inst->last_rendered)) +
                            "), not frame " + std::to_string(frame));
        cv::Mat m(inst->info.height, inst->info.width, CV_8U, mask, static_cast<size_t>(stride));
        if (!inst->last_mask.empty()) {
            inst->last_mask.copyTo(m);
            return AEROSTAB_OK;
        }
        // Other borders: where the frame's own pixels land (a white frame through its correction).
        const cv::Matx23d a =
            inst->compensator->plan().corrections[static_cast<size_t>(frame)].to_pixel_affine(inst->info.width, inst->info.height);
        cv::Mat cover;
        cv::warpAffine(cv::Mat(m.size(), CV_8U, cv::Scalar(255)), cover, a, m.size(), cv::INTER_LINEAR,
                       cv::BORDER_CONSTANT, cv::Scalar(0));
        m.setTo(AEROSTAB_MASK_EMPTY);
        m.setTo(AEROSTAB_MASK_CURRENT, cover >= 128);
        return AEROSTAB_OK;
    });
}

aerostab_status api_end_render(aerostab_instance* inst) {
    return guarded(inst, [&] {
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "end_render without begin_render");
        finish_after(inst);
        inst->fill.reset();
        inst->queue_times.clear();
        inst->compensator.reset();
        inst->state = aerostab_instance::State::Idle;
        return AEROSTAB_OK;
    });
}

aerostab_status api_find_frame(aerostab_instance* inst, double time, int64_t* index) {
    return guarded(inst, [&] {
        if (!index) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL index");
        if (inst->state != aerostab_instance::State::Rendering)
            return fail(inst, AEROSTAB_ERR_STATE, "find_frame outside begin_render/end_render");
        if (!inst->frame_times) inst->frame_times = std::make_unique<plugin::FrameTimes>(inst->log, inst->settings.log);
        const plugin::FrameTimes& t = *inst->frame_times;
        if (!t.error().empty()) return fail(inst, AEROSTAB_ERR_LOG, t.error());
        std::string why;
        return t.find(time, *index, why) ? AEROSTAB_OK : fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, why);
    });
}

}  // namespace aerostab::plugin
