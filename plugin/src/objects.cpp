// objects.cpp — moving objects through the ABI: boxes between input and
// stabilized pixels, detect=after's tracks, get_objects.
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
#include <sstream>
#include <string>
#include <opencv2/imgproc.hpp>

#include "instance.hpp"

using namespace aerostab;

namespace aerostab::plugin {

// A box (edge convention) through a similarity of a w x h frame: the box
// around the four mapped corners.
cv::Rect2d map_box(double x, double y, double w, double h, const Similarity& s, int fw, int fh) {
    const cv::Matx23d A = s.to_pixel_affine(fw, fh);
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const cv::Point2d c : {cv::Point2d(x, y), cv::Point2d(x + w, y), cv::Point2d(x, y + h), cv::Point2d(x + w, y + h)}) {
        const cv::Point2d q(c.x - 0.5, c.y - 0.5);
        const double u = A(0, 0) * q.x + A(0, 1) * q.y + A(0, 2) + 0.5, v = A(1, 0) * q.x + A(1, 1) * q.y + A(1, 2) + 0.5;
        x0 = std::min(x0, u);
        x1 = std::max(x1, u);
        y0 = std::min(y0, v);
        y1 = std::max(y1, v);
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

ObjectRecord mapped(const ObjectRecord& o, const Similarity& s, int fw, int fh) {
    ObjectRecord r = o;
    const cv::Rect2d b = map_box(o.x, o.y, o.w, o.h, s, fw, fh);
    r.x = b.x;
    r.y = b.y;
    r.w = b.width;
    r.h = b.height;
    return r;
}

// "param detect integrated"; logs written before the parameter registry say "param objects integrated".
bool log_has_objects(const AnalysisLog& log) {
    for (const auto& [k, v] : log.params)
        if ((k == "detect" || k == "objects") && v == "integrated") return true;
    return false;
}

// Ends detect=after: its tracks, per frame, in both coordinate systems.
void finish_after(aerostab_instance* inst) {
    if (!inst->after || inst->after_done) return;
    const size_t n = inst->log.frames.size();
    inst->after_input.assign(n, {});
    inst->after_stabilized.assign(n, {});
    const RenderPlan& plan = inst->compensator->plan();
    const int w = inst->info.width, h = inst->info.height;
    for (const FinishedTrack& t : inst->after->finish())
        for (const TrackPoint& p : t.points) {
            if (p.frame < 0 || p.frame >= static_cast<int64_t>(n)) continue;
            ObjectRecord o;
            o.track_id = t.id;
            o.x = p.box.x;
            o.y = p.box.y;
            o.w = p.box.width;
            o.h = p.box.height;
            o.confidence = p.confidence;
            o.state = p.measured ? ObjectState::Measured : ObjectState::Predicted;
            inst->after_stabilized[static_cast<size_t>(p.frame)].push_back(o);
            inst->after_input[static_cast<size_t>(p.frame)].push_back(
                mapped(o, plan.corrections[static_cast<size_t>(p.frame)].inverse(), w, h));
        }
    auto by_id = [](const ObjectRecord& a, const ObjectRecord& b) { return a.track_id < b.track_id; };
    for (auto& f : inst->after_input) std::sort(f.begin(), f.end(), by_id);
    for (auto& f : inst->after_stabilized) std::sort(f.begin(), f.end(), by_id);
    inst->after.reset();
    inst->after_done = true;
}

aerostab_status api_get_objects(aerostab_instance* inst, int64_t frame, int32_t coords, aerostab_object* out,
                                size_t capacity, size_t* count) {
    return guarded(inst, [&] {
        if (!count) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL count");
        *count = 0;
        if (coords != AEROSTAB_COORDS_INPUT && coords != AEROSTAB_COORDS_STABILIZED)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "unknown coordinates " + std::to_string(coords));
        if (inst->state == aerostab_instance::State::Analyzing)
            return fail(inst, AEROSTAB_ERR_STATE, "get_objects during pass 1 (the tracks are known at end_analysis)");
        if (!inst->have_log)
            return fail(inst, AEROSTAB_ERR_STATE, "get_objects needs end_analysis or begin_render first");
        const int64_t n = static_cast<int64_t>(inst->log.frames.size());
        if (frame < 0 || frame >= n)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT,
                        "frame " + std::to_string(frame) + " is not in the clip (" + std::to_string(n) + " frames)");
        const bool after = inst->after || inst->after_done;
        if (!after && !log_has_objects(inst->log))
            return fail(inst, AEROSTAB_ERR_STATE,
                        inst->settings.detect == "after"
                            ? "detect=after: the objects are known once pass 2 has rendered the frames"
                            : "no moving-object detection ran (the log has none; set detect=integrated for pass 1)");
        std::vector<ObjectRecord> recs;
        if (after) {
            finish_after(inst);
            recs = (coords == AEROSTAB_COORDS_INPUT ? inst->after_input : inst->after_stabilized)[static_cast<size_t>(frame)];
        } else {
            recs = inst->log.frames[static_cast<size_t>(frame)].objects;
            if (coords == AEROSTAB_COORDS_STABILIZED) {
                const RenderPlan* plan = inst->compensator ? &inst->compensator->plan() : inst->query_plan.get();
                if (!plan) {
                    try {
                        inst->query_plan = std::make_unique<RenderPlan>(plan_render(inst->log, inst->settings.render));
                    } catch (const std::invalid_argument& e) {
                        return fail(inst, AEROSTAB_ERR_BAD_VALUE, e.what());
                    }
                    plan = inst->query_plan.get();
                }
                for (auto& o : recs)
                    o = mapped(o, plan->corrections[static_cast<size_t>(frame)], inst->log.width, inst->log.height);
            }
        }
        *count = recs.size();
        if (!out) return AEROSTAB_OK;
        if (capacity < recs.size())
            return fail(inst, AEROSTAB_ERR_BAD_VALUE,
                        "buffer too small: frame " + std::to_string(frame) + " has " + std::to_string(recs.size()) +
                            " objects, room for " + std::to_string(capacity));
        for (size_t i = 0; i < recs.size(); ++i) {
            aerostab_object& o = out[i];
            o.frame = frame;
            o.track_id = recs[i].track_id;
            o.state = recs[i].state == ObjectState::Measured ? AEROSTAB_OBJECT_MEASURED : AEROSTAB_OBJECT_PREDICTED;
            o.x = recs[i].x;
            o.y = recs[i].y;
            o.w = recs[i].w;
            o.h = recs[i].h;
            o.confidence = recs[i].confidence;
        }
        return AEROSTAB_OK;
    });
}

}  // namespace aerostab::plugin
