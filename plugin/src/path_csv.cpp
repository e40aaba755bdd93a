#include "path_csv.hpp"

#include <cmath>
#include <cstdio>

#include "aerostab/camera_path.hpp"
#include "aerostab/zoom.hpp"

namespace aerostab::plugin {

std::string path_csv_text(const RenderPlan& plan, int width, int height, const std::string& smoother) {
    const PathSignals m = to_signals(plan.views), s = to_signals(plan.intended);
    const double deg = 180.0 / M_PI;
    std::string out;
    char line[512];
    std::snprintf(line, sizeof line,
                  "# aerostab path v1 width=%d height=%d zoom=%.6f smoother=%s limited=%d held=%d solves=%d solver_ms=%.1f\n",
                  width, height, plan.zoom, smoother.c_str(), plan.limited_frames, plan.held_frames, plan.solver.solves,
                  plan.solver.seconds * 1e3);
    out += line;
    out += "# x, y: the view centre in frame-0 pixels; _smooth: the intended path; _lo/_hi: how far the intended "
           "value may go on that axis, the others held, with the crop inside the frame (empty: a border shows)\n";
    out += "frame,x,y,angle_deg,scale,x_smooth,y_smooth,angle_deg_smooth,scale_smooth,x_lo,x_hi,y_lo,y_hi,"
           "angle_deg_lo,angle_deg_hi,scale_lo,scale_hi\n";
    for (size_t k = 0; k < plan.views.size(); ++k) {
        std::snprintf(line, sizeof line, "%zu,%.4f,%.4f,%.5f,%.6f,%.4f,%.4f,%.5f,%.6f", k, m.x[k], m.y[k],
                      m.angle[k] * deg, std::exp(m.log_scale[k]), s.x[k], s.y[k], s.angle[k] * deg,
                      std::exp(s.log_scale[k]));
        out += line;
        const CropRoom r = crop_room(plan.views[k], plan.intended[k], plan.zoom, width, height);
        if (std::isnan(r.x.lo)) {
            out += ",,,,,,,,\n";
            continue;
        }
        std::snprintf(line, sizeof line, ",%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.6f,%.6f\n", s.x[k] + r.x.lo,
                      s.x[k] + r.x.hi, s.y[k] + r.y.lo, s.y[k] + r.y.hi, (s.angle[k] + r.angle.lo) * deg,
                      (s.angle[k] + r.angle.hi) * deg, std::exp(s.log_scale[k] + r.log_scale.lo),
                      std::exp(s.log_scale[k] + r.log_scale.hi));
        out += line;
    }
    return out;
}

}  // namespace aerostab::plugin
