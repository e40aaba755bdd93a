// render_plan.hpp — pass 2's planning step: from the log's motions to one
// correction per frame (smoothing, correction limits, zoom), done once for
// the whole clip before the first frame is rendered.
#pragma once

#include <string>
#include <vector>

#include "aerostab/analysis_log.hpp"
#include "aerostab/similarity.hpp"

namespace aerostab {

struct RenderParams {
    std::string smoother = "gaussian";
    int smoothing = 15;          // radius in frames (window 2r+1)
    std::string border = "crop"; // black | replicate | crop
    double zoom = 0.0;           // 0 = automatic (crop only), else a fixed zoom >= 1
    double max_zoom = 1.1;       // upper bound of the automatic zoom; corrections are limited to fit it
    // Automatic zoom: the 99th percentile of the zoom a gentle reference
    // smoothing (Gaussian, this radius) would need; the real path is then as
    // smooth as `smoothing` allows inside that crop. 0 = use max_zoom itself.
    int zoom_reference = 6;
};

struct RenderPlan {
    std::vector<Similarity> views;        // actual camera path
    std::vector<Similarity> intended;     // after smoothing and limits
    std::vector<Similarity> corrections;  // frame k -> output, zoom included
    double zoom = 1.0;
    double zoom_budget = 1.0;             // what the automatic zoom was allowed
    int limited_frames = 0;               // frames whose correction was cut back to fit max_zoom
};

// Throws std::invalid_argument on bad parameters.
RenderPlan plan_render(const AnalysisLog& log, const RenderParams& params);

}  // namespace aerostab
