// shake_refinement.hpp — the last step of the l1 path: inside each frame's
// crop room, the view centre is moved to where the path's 1 s high-pass
// energy (what a viewer sees as shake) is least.
//
// The L1 path and its rounding are a good shape (held, straight, parabolic)
// but do not use all of the room the crop leaves: on the handheld scene at
// vid.stab's zoom, the view centre's x kept 0.61 px of 1 s high-pass motion
// where 0.47 fit (docs/camera_path.md, "Shake refinement"). This step
// minimises, per axis x and y of the view centre (the angle and the scale
// held as planned),
//
//     sum_k (c_k - mean(c_{k-h_k} .. c_{k+h_k}))^2,  h_k = min(h, k, n-1-k),
//
// subject to c_k inside the frame's crop room (crop_room, zoom.hpp), by
// projected accelerated gradient (FISTA). Every frame counts, the clip's
// ends too (their windows shrink), so the ends stay as smooth as the rest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

struct ShakeRefinementParams {
    int half_window = 15;   // h: frames each side (about 0.5 s)
    int iterations = 300;   // converged by 200 on the scenes of docs/camera_path.md
    double margin = 0.02;   // px kept inside the room on each side (x and y move together)
};

// Moves the x and y of `intended` (views: the camera's own, the same length)
// inside each frame's room for the zoom limit limits[k], per shot (shots:
// the first frame of each). Frames whose intended view already shows a
// border stay where they are; a frame whose move, x and y together, would
// pass the crop is moved less, as far as fits. Returns the largest move, px.
// Frames with fixed[k] != 0 (fixed empty: none) stay too: the lock's held
// spans, whose constant view is the point (refined, a hover's view drifted
// 1.46 px from its first frame on average, against 1.14 px held).
double refine_shake(const std::vector<Similarity>& views, std::vector<Similarity>& intended,
                    const std::vector<size_t>& shots, const std::vector<double>& limits, int width, int height,
                    const std::vector<uint8_t>& fixed = {}, const ShakeRefinementParams& p = {});

// The objective above on one signal (exposed for the tests).
double high_pass_energy(const std::vector<double>& c, int half_window);

}  // namespace aerostab
