#include "aerostab/render_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "aerostab/camera_path.hpp"
#include "aerostab/l1_path.hpp"
#include "aerostab/shake_refinement.hpp"
#include "aerostab/smoother.hpp"
#include "aerostab/zoom.hpp"

namespace aerostab {

namespace {

// The correction scaled towards identity: lambda = 0 is no correction.
Similarity partial(const Similarity& c, double lambda) {
    return Similarity::from_params(std::exp(lambda * std::log(c.scale())), lambda * c.angle(), lambda * c.tx,
                                   lambda * c.ty);
}

// Cuts back every correction that would need more than its frame's zoom
// limit (max_zoom[k]) to hide its borders. Returns how many frames were cut.
int clamp_corrections(const std::vector<Similarity>& views, std::vector<Similarity>& intended,
                      const std::vector<double>& max_zoom, int w, int h) {
    int cut = 0;
    for (size_t k = 0; k < views.size(); ++k) {
        const Similarity c = intended[k].inverse().after(views[k]);
        if (required_zoom(c, w, h) <= max_zoom[k]) continue;
        double lo = 0.0, hi = 1.0;
        for (int i = 0; i < 40; ++i) {
            const double mid = 0.5 * (lo + hi);
            (required_zoom(partial(c, mid), w, h) <= max_zoom[k] ? lo : hi) = mid;
        }
        intended[k] = views[k].after(partial(c, lo).inverse());
        ++cut;
    }
    return cut;
}

// The automatic crop budget, vid.stab's rule (optzoom=1) on our motion: the
// zoom that hides the translation of 98% of the corrections a reference
// smoothing would need (the 1st and 99th percentiles, per axis), within
// [1, max_zoom]. Rotation is left to the path, which keeps inside it.
double automatic_budget(const std::vector<Similarity>& views, const std::vector<size_t>& shots,
                        const RenderParams& p, int w, int h) {
    if (p.zoom_reference <= 0) return p.max_zoom;
    const auto ref = GaussianSmoother(p.zoom_reference).smooth_path(views, shots);
    std::vector<double> tx, ty;
    for (const auto& c : corrections(views, ref)) tx.push_back(c.tx), ty.push_back(c.ty);
    if (tx.empty()) return 1.0;
    auto reach = [](std::vector<double>& t) {
        const size_t lo = static_cast<size_t>(0.01 * t.size()), hi = std::min(t.size() - 1, t.size() - 1 - lo);
        std::nth_element(t.begin(), t.begin() + lo, t.end());
        const double low = t[lo];
        std::nth_element(t.begin(), t.begin() + hi, t.end());
        return std::max(t[hi], -low);
    };
    const double z = 1.0 + 2.0 * std::max(reach(tx) / w, reach(ty) / h) * (p.smoothness / 50.0);
    return std::clamp(z, 1.0, p.max_zoom);
}

// A low-pass smoother, then limited to the per-frame zoom limits: limit,
// re-smooth what the limit bent, and repeat, so the result stays smooth where
// it can and inside the limits everywhere.
void smooth_within_budget(RenderPlan& plan, const Smoother& smoother, const std::vector<size_t>& shots,
                          const std::vector<double>& limits, int w, int h) {
    for (int round = 0; round < 6; ++round) {
        const int cut = clamp_corrections(plan.views, plan.intended, limits, w, h);
        if (round == 0) plan.limited_frames = cut;
        if (cut == 0) break;
        if (round < 5) plan.intended = smoother.smooth_path(plan.intended, shots);
        else break;
    }
    clamp_corrections(plan.views, plan.intended, limits, w, h);
}

// Frames where the camera means to stay put (hover, tripod): the measured
// path low-passed over about two seconds moves less than kHoldSpeed corner px
// per frame, for at least kHoldFrames frames in a row. A slow pan of 0.2 px
// per frame (a frame width in a minute at 640 px) is not held.
constexpr double kHoldSpeed = 0.1;  // at a 400 px half diagonal; scaled with the frame
constexpr int kHoldFrames = 30;
constexpr double kHoldGain = 20.0;   // the D1 weight of a held frame, times the usual
// How far a held frame's output window may pass its frame's edge, as a share
// of the half-size (0.5% of the width and height; real picture >= 99%): the
// hover's shake peaks outgrow vid.stab's crop, and following them would move
// the held view. The render replicates the frame's edge into that sliver.
constexpr double kHoldOverscan = 0.005;

// The mean view zoom (plan_render): how closely it must meet the zoom asked
// for, and how many times the path may be planned again to meet it.
constexpr double kMeanZoomTolerance = 2e-4;  // above: too much; 5x below: give back
constexpr int kMeanZoomPlans = 3;

std::vector<double> held_frames(const std::vector<Similarity>& views, const std::vector<size_t>& shots, int w,
                                int h) {
    const double r = std::hypot(w, h) * 0.5;
    const auto slow = GaussianSmoother(45).smooth_path(views, shots);
    const PathSignals s = to_signals(slow);
    const size_t n = views.size();
    std::vector<char> still(n, 0);
    for (size_t k = 1; k + 1 < n; ++k) {
        const double dx = 0.5 * (s.x[k + 1] - s.x[k - 1]), dy = 0.5 * (s.y[k + 1] - s.y[k - 1]);
        const double da = 0.5 * (s.angle[k + 1] - s.angle[k - 1]) * r;
        const double dl = 0.5 * (s.log_scale[k + 1] - s.log_scale[k - 1]) * r;
        still[k] = std::sqrt(dx * dx + dy * dy + da * da + dl * dl) < kHoldSpeed * r / 400.0;
    }
    if (n > 1) still[0] = still[1], still[n - 1] = still[n - 2];
    std::vector<double> hold(n, 1.0);
    for (size_t k = 0; k < n;) {
        size_t e = k;
        while (e < n && still[e]) ++e;
        if (e - k >= static_cast<size_t>(kHoldFrames))
            std::fill(hold.begin() + k, hold.begin() + e, kHoldGain);
        k = e == k ? k + 1 : e;
    }
    return hold;
}

// The L1 path inside the crop room, its joints then rounded by a Gaussian of
// radius `smoothing` kept inside the same room. The L1 pieces alone are
// straight or parabolic with short turns, which a viewer (and the 1 s
// residual-shake measure) sees as small jerks; rounded, they are steadier
// than either part alone at the same crop (docs/camera_path.md). `room` is
// the crop the path may use, `hold` the lock's D1 gains (held_frames).
void smooth_l1(RenderPlan& plan, const RenderParams& p, const std::vector<size_t>& shots, bool crop, double room,
               const std::vector<double>& hold, int w, int h, int half_window, L1WarmStart& warm) {
    L1PathParams lp;
    lp.max_correction[0] = lp.max_correction[1] = p.max_shift;
    lp.max_correction[2] = p.max_angle * M_PI / 180.0 * std::hypot(w, h) * 0.5;
    const int radius = static_cast<int>(std::lround(p.smoothing * p.smoothness / 50.0));
    // A held frame's crop may overscan (kHoldOverscan); only with
    // border=crop: painted borders get their room from the budget already.
    std::vector<double> limits(plan.views.size(), room);
    if (crop)
        for (size_t k = 0; k < hold.size(); ++k)
            if (hold[k] > 1.0) limits[k] = room * (1.0 + kHoldOverscan);
    L1PathStats stats;  // summed over the solves of plan_render
    plan.intended = l1_smooth_path(plan.views, shots, w, h, room, lp, hold, &stats, limits, &warm);
    plan.solver.solves += stats.solves, plan.solver.failed += stats.failed, plan.solver.seconds += stats.seconds;
    if (radius > 0) {
        const GaussianSmoother round(radius);
        plan.intended = round.smooth_path(plan.intended, shots);
        smooth_within_budget(plan, round, shots, limits, w, h);
    } else {
        plan.limited_frames = clamp_corrections(plan.views, plan.intended, limits, w, h);
    }
    // The rounded path leaves room unused: spend it on the 1 s shake; where the
    // lock holds the view, only on the moves the crop forced.
    std::vector<uint8_t> held(hold.size(), 0);
    for (size_t k = 0; k < hold.size(); ++k) held[k] = hold[k] > 1.0;
    ShakeRefinementParams sp;
    sp.half_window = half_window;
    refine_shake(plan.views, plan.intended, shots, limits, w, h, held, sp);
}

// The zoom of the planned path: its crop (the least that hides every border
// with the automatic zoom, at most `room`; else `room` itself) and the mean
// view zoom, the crop times the geometric mean of the corrections' scales
// (above 1 when the path zooms in beyond the crop on average).
struct PathZoom {
    double crop = 1.0, mean = 1.0;
};

PathZoom path_zoom(const RenderPlan& plan, double room, bool auto_zoom, int w, int h) {
    PathZoom z;
    double sum = 0.0;
    const auto cs = corrections(plan.views, plan.intended);
    for (const auto& c : cs) {
        if (auto_zoom) z.crop = std::max(z.crop, required_zoom(c, w, h));
        sum += std::log(c.scale());
    }
    z.crop = auto_zoom ? std::min(z.crop, room) : room;
    z.mean = z.crop * (cs.empty() ? 1.0 : std::exp(sum / static_cast<double>(cs.size())));
    return z;
}

// The largest crop r <= target whose path has a mean view zoom
// v(r) = crop * mean correction scale <= target, `plan` left planned in it.
// v falls more slowly than r (with less room the path zooms in more), so
// the search starts at target / extra, then interpolates inside the bracket
// of crops known to pass and to fail (regula falsi), for at most
// kMeanZoomPlans plans more. One suffices on the scenes of
// docs/camera_path.md; a 208x160 clip needed three.
template <class PlanPath>
double fit_mean_zoom(RenderPlan& plan, double target, bool auto_zoom, int w, int h, PlanPath&& plan_path) {
    auto mean_zoom = [&](double r) { return path_zoom(plan, r, auto_zoom, w, h).mean; };
    const double ok = target * (1.0 + kMeanZoomTolerance), close = target * (1.0 - 5.0 * kMeanZoomTolerance);
    const PathZoom first = path_zoom(plan, target, auto_zoom, w, h);
    double hi = target, v_hi = first.mean;  // fails, unless it passes at once
    if (v_hi <= ok) return target;
    double lo = 0.0, v_lo = 0.0;  // lo = 0: no passing crop found yet
    double r = std::max(1.0, target / (first.mean / first.crop)), current = target;
    double r_prev = target, v_prev = v_hi;
    for (int pass = 0; pass < kMeanZoomPlans; ++pass) {
        plan_path(r);
        current = r;
        const double v = mean_zoom(r);
        if (v <= ok) {
            lo = r, v_lo = v;
            if (v >= close) break;
        } else {
            hi = r, v_hi = v;
            if (r <= 1.0) break;  // no crop at all: nothing left to give
        }
        // Inside the bracket once there is one, else the secant of the last two.
        const double next = lo > 0.0  ? lo + (target - v_lo) * (hi - lo) / (v_hi - v_lo)
                            : v != v_prev ? r + (target - v) * (r - r_prev) / (v - v_prev)
                                          : r * target / v;
        r_prev = r, v_prev = v;
        const double floor = lo > 0.0 ? lo : 1.0, span = hi - floor;
        r = std::clamp(next, floor + 0.05 * span, hi - 0.05 * span);
    }
    if (lo > 0.0 && current != lo) plan_path(lo), current = lo;  // the best crop that passed
    return current;
}

}  // namespace

RenderPlan plan_render(const AnalysisLog& log, const RenderParams& p) {
    const bool l1 = p.smoother == "l1";
    const auto smoother = l1 ? nullptr : make_smoother(p.smoother, p.smoothing);
    if (!l1 && !smoother) throw std::invalid_argument("unknown smoother '" + p.smoother + "' or negative smoothing");
    if (p.border != "black" && p.border != "replicate" && p.border != "crop" && p.border != "fill")
        throw std::invalid_argument("unknown border mode '" + p.border + "'");
    if (!(p.zoom == 0.0 || p.zoom >= 1.0)) throw std::invalid_argument("zoom must be 0 (auto) or >= 1");
    if (!(p.max_zoom >= 1.0)) throw std::invalid_argument("max_zoom must be >= 1");
    if (p.lock != "auto" && p.lock != "on" && p.lock != "off")
        throw std::invalid_argument("lock must be auto, on or off");
    if (!(p.smoothness >= 0.0 && p.smoothness <= 100.0)) throw std::invalid_argument("smoothness must be 0..100");
    const int w = log.width, h = log.height;

    RenderPlan plan;
    plan.views = accumulate_views(usable_motions(log.frames));
    const std::vector<size_t> shots = shot_starts(log.frames);
    const bool crop = p.border == "crop";
    const bool auto_zoom = crop && p.zoom == 0.0;
    const double budget = auto_zoom || (l1 && !crop) ? automatic_budget(plan.views, shots, p, w, h) : p.max_zoom;
    plan.zoom_budget = budget;
    // The crop the path may use: the zoom asked for, or the budget; with
    // painted borders (l1) the budget is room to smooth in, not a zoom.
    double room = crop && p.zoom >= 1.0 ? p.zoom : l1 ? std::max(budget, p.zoom) : budget;
    std::vector<double> hold;  // the lock: the same for every plan
    if (l1 && p.lock == "on") hold.assign(plan.views.size(), kHoldGain);
    else if (l1 && p.lock == "auto") hold = held_frames(plan.views, shots, w, h);
    plan.held_frames = static_cast<int>(std::count(hold.begin(), hold.end(), kHoldGain));
    // The shake refinement's window: about 1 s (15 frames each side at 30 fps).
    const double fps = log.fps_num > 0 && log.fps_den > 0 ? double(log.fps_num) / log.fps_den : 30.0;
    const int half_window = std::clamp(static_cast<int>(std::lround(0.5 * fps)), 1, 120);
    L1WarmStart warm;  // the re-plans start from the first plan's LP bases
    auto plan_path = [&](double r) {
        if (l1) {
            smooth_l1(plan, p, shots, crop, r, hold, w, h, half_window, warm);
        } else {
            plan.intended = smoother->smooth_path(plan.views, shots);
            if (crop)  // kept inside the crop, automatic or given
                smooth_within_budget(plan, *smoother, shots, std::vector<double>(plan.views.size(), r), w, h);
        }
    };
    plan_path(room);
    // The zoom a viewer sees is the crop times the mean scale of the
    // corrections, and that mean is above 1: the l1 path zooms in to buy room,
    // and a limited correction keeps more of a zoom-in than of a zoom-out. The
    // zoom asked for (or the budget) is that mean view zoom, so the crop is
    // the largest whose mean meets it (docs/camera_path.md, "Zoom").
    if (crop) room = fit_mean_zoom(plan, room, auto_zoom, w, h, plan_path);

    const auto raw = corrections(plan.views, plan.intended);
    plan.zoom = crop ? path_zoom(plan, room, auto_zoom, w, h).crop : p.zoom >= 1.0 ? p.zoom : 1.0;
    plan.corrections.reserve(raw.size());
    for (const auto& c : raw) plan.corrections.push_back(zoom_about_centre(plan.zoom).after(c));
    return plan;
}

}  // namespace aerostab
