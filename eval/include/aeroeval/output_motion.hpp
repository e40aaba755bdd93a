// output_motion.hpp — how far a stabilizer's output view moves from the
// clip's INTENDED camera: the figure a large mover cannot fool, because it
// needs no registration of the output to the ground.
//
// Input: per output frame k, H_k (world -> output frame; e.g. the clip's
// true camera carried over by B_t, metrics_engine.cpp, where the mover is
// warped with everything else) and the intended camera I_k (world -> frame,
// synth's path CSV). D_k = H_k I_k^-1 maps the intended view to the output;
// an output that follows the intended camera has a constant D_k (its crop
// and offset). For the probe points q (the frame centre and its 4 corners)
//   w_k(q) = D_r D_k^-1 q - q          output px, r = the first frame with a view
// is how far the content at q moved from where frame r showed it, beyond
// the intended motion. Reported:
//   drift     = mean_k |w_k(q)|                 (static camera: the output's motion
//                                                from its first frame)
//   deviation = mean_k |w_k(q) - mean_k w_k(q)| (any camera: the deviation from the
//                                                intended path, a constant offset allowed)
// each for the centre and as the mean over the corners, and the largest
// |w_k| (any probe). The intended paths of synth are smooth by construction
// (constant rates), so they are their own low-pass.
#pragma once

#include "aeroeval/camera.hpp"

#include <optional>
#include <vector>

namespace aeroeval {

struct OutputMotion {
    int frames = 0;               // frames with a view
    bool static_camera = false;   // the intended camera does not move (the drift is the figure)
    double drift_centre = 0, drift_corners = 0, drift_max = 0;
    double deviation_centre = 0, deviation_corners = 0;
    // The figure for a table: the drift for a static camera, else the deviation (centre and corners averaged).
    double figure() const {
        return static_camera ? 0.5 * (drift_centre + drift_corners) : 0.5 * (deviation_centre + deviation_corners);
    }
};

// Throws std::invalid_argument when the sizes differ or no frame has a view.
OutputMotion outputMotion(const std::vector<std::optional<Mat3>>& view, const std::vector<Mat3>& intended,
                          cv::Size frame);

}  // namespace aeroeval
