// render_plan.hpp — pass 2's planning step: from the log's motions to one
// correction per frame (smoothing, correction limits, zoom), done once for
// the whole clip before the first frame is rendered.
#pragma once

#include <string>
#include <vector>

#include "aerostab/analysis_log.hpp"
#include "aerostab/l1_path.hpp"
#include "aerostab/similarity.hpp"

namespace aerostab {

struct RenderParams {
    std::string smoother = "l1";  // l1 (l1_path.hpp) | gaussian | median | median+gaussian
    // The low-pass smoothers' radius in frames (window 2r+1); with l1, the
    // radius of the Gaussian that rounds the L1 path's joints (0 = none).
    int smoothing = 15;
    std::string border = "crop"; // black | replicate | crop
    double zoom = 0.0;           // 0 = automatic (crop only), else a fixed zoom >= 1 (border=crop: the mean view zoom)
    double max_zoom = 1.1;       // upper bound of the automatic zoom; corrections are limited to fit it
    // Automatic zoom: vid.stab's rule (optzoom=1) on our own motion: the zoom
    // that hides the translations of 98% of the corrections a Gaussian of
    // this radius would need. The path then uses that crop as well as it can.
    // 0 = use max_zoom itself.
    int zoom_reference = 10;
    // The one knob: how much crop the path may spend, relative to the rule
    // above (50 = as vid.stab, 100 = twice its margin, 0 = no stabilization);
    // the rounding radius scales with it too.
    double smoothness = 50.0;
    // Hold the camera still where it means to be (l1 only): auto = spans
    // whose intended motion is about zero (hover, tripod), on = everywhere
    // the crop allows, off.
    std::string lock = "auto";
    // Correction limits (l1 only; 0 = none): the largest shift (px) and
    // rotation (degrees) the path may add to the camera's own.
    double max_shift = 0.0;
    double max_angle = 0.0;
};

struct RenderPlan {
    std::vector<Similarity> views;        // actual camera path
    std::vector<Similarity> intended;     // after smoothing and limits
    std::vector<Similarity> corrections;  // frame k -> output, zoom included
    double zoom = 1.0;                    // the crop; the mean view zoom is this times the corrections' mean scale
    double zoom_budget = 1.0;             // what the automatic zoom was allowed
    int limited_frames = 0;               // frames whose correction was cut back to fit max_zoom
    L1PathStats solver;                   // smoother l1: the LPs solved and their time
    int held_frames = 0;                  // frames held still by the lock
};

// Throws std::invalid_argument on bad parameters.
RenderPlan plan_render(const AnalysisLog& log, const RenderParams& params);

}  // namespace aerostab
