#include "aerostab/render_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "aerostab/camera_path.hpp"
#include "aerostab/smoother.hpp"
#include "aerostab/zoom.hpp"

namespace aerostab {

namespace {

// The correction scaled towards identity: lambda = 0 is no correction.
Similarity partial(const Similarity& c, double lambda) {
    return Similarity::from_params(std::exp(lambda * std::log(c.scale())), lambda * c.angle(), lambda * c.tx,
                                   lambda * c.ty);
}

// Cuts back every correction that would need more than max_zoom to hide its
// borders. Returns how many frames were cut.
int clamp_corrections(const std::vector<Similarity>& views, std::vector<Similarity>& intended, double max_zoom,
                      int w, int h) {
    int cut = 0;
    for (size_t k = 0; k < views.size(); ++k) {
        const Similarity c = intended[k].inverse().after(views[k]);
        if (required_zoom(c, w, h) <= max_zoom) continue;
        double lo = 0.0, hi = 1.0;
        for (int i = 0; i < 40; ++i) {
            const double mid = 0.5 * (lo + hi);
            (required_zoom(partial(c, mid), w, h) <= max_zoom ? lo : hi) = mid;
        }
        intended[k] = views[k].after(partial(c, lo).inverse());
        ++cut;
    }
    return cut;
}

}  // namespace

RenderPlan plan_render(const AnalysisLog& log, const RenderParams& p) {
    const auto smoother = make_smoother(p.smoother, p.smoothing);
    if (!smoother) throw std::invalid_argument("unknown smoother '" + p.smoother + "' or negative smoothing");
    if (p.border != "black" && p.border != "replicate" && p.border != "crop" && p.border != "fill")
        throw std::invalid_argument("unknown border mode '" + p.border + "'");
    if (!(p.zoom == 0.0 || p.zoom >= 1.0)) throw std::invalid_argument("zoom must be 0 (auto) or >= 1");
    if (!(p.max_zoom >= 1.0)) throw std::invalid_argument("max_zoom must be >= 1");
    const int w = log.width, h = log.height;

    RenderPlan plan;
    plan.views = accumulate_views(usable_motions(log.frames));
    const std::vector<size_t> shots = shot_starts(log.frames);
    plan.intended = smoother->smooth_path(plan.views, shots);

    const bool auto_zoom = p.border == "crop" && p.zoom == 0.0;
    double budget = p.max_zoom;
    if (auto_zoom && p.zoom_reference > 0) {
        const auto ref = GaussianSmoother(p.zoom_reference).smooth_path(plan.views, shots);
        std::vector<double> z;
        for (const auto& c : corrections(plan.views, ref)) z.push_back(required_zoom(c, w, h));
        if (!z.empty()) {
            const size_t q = std::min(z.size() - 1, static_cast<size_t>(0.99 * z.size()));
            std::nth_element(z.begin(), z.begin() + q, z.end());
            budget = std::clamp(z[q], 1.0, p.max_zoom);
        }
    }
    plan.zoom_budget = budget;
    if (auto_zoom) {
        // Limit, re-smooth what the limit bent, and repeat: the result stays
        // smooth where it can and inside the zoom budget everywhere.
        for (int round = 0; round < 6; ++round) {
            const int cut = clamp_corrections(plan.views, plan.intended, budget, w, h);
            if (round == 0) plan.limited_frames = cut;
            if (cut == 0) break;
            if (round < 5) plan.intended = smoother->smooth_path(plan.intended, shots);
            else break;
        }
        clamp_corrections(plan.views, plan.intended, budget, w, h);
    }

    const auto raw = corrections(plan.views, plan.intended);
    if (auto_zoom) {
        plan.zoom = 1.0;
        for (const auto& c : raw) plan.zoom = std::max(plan.zoom, required_zoom(c, w, h));
        plan.zoom = std::min(plan.zoom, budget);
    } else {
        plan.zoom = p.zoom >= 1.0 ? p.zoom : 1.0;
    }
    plan.corrections.reserve(raw.size());
    for (const auto& c : raw) plan.corrections.push_back(zoom_about_centre(plan.zoom).after(c));
    return plan;
}

}  // namespace aerostab
