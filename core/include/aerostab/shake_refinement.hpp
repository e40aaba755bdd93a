// shake_refinement.hpp — the last step of the l1 path: inside each frame's
// crop, the view is moved to where the path's 1 s high-pass energy (what a
// viewer sees as shake) is least over the whole picture.
//
// The L1 path and its rounding are a good shape (held, straight, parabolic)
// but do not use all of the room the crop leaves, and they spend it on the
// angle and the position separately, though both take the same corner room:
// on the handheld scene the rotation's correction took most of it (a fixed
// crop would allow 0.43 px of centre shake without the rotation, 0.95 px
// with it; docs/camera_path.md, "Shake refinement"). This step moves x, y and
// the angle of the view together (the scale held as planned), minimising
//
//     sum over x, y, arc of  sum_k (c_k - mean(c_{k-h_k} .. c_{k+h_k}))^2,
//     h_k = min(h, k, n-1-k),  arc = angle * the output's half diagonal / sqrt(3),
//
// the shake of the centre plus that of the picture's turn: the mean over
// every pixel of its squared 1 s deviation is that sum (the half diagonal
// / sqrt(3) is the picture's RMS radius). Weighted at the corners instead
// (the half diagonal), the centre was 7-33% shakier and the corners 2-8%
// steadier (docs/camera_path.md, "The picture's turn"). Subject to the
// crop inside every frame (crop_polytope, zoom.hpp), by projected
// accelerated gradient (FISTA). Every frame counts, the clip's ends too
// (their windows shrink), so the ends stay as smooth as the rest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

struct ShakeRefinementParams {
    int half_window = 15;   // h: frames each side (about 0.5 s)
    int iterations = 300;   // converged by 200 on the scenes of docs/camera_path.md
    double margin = 0.02;   // px kept inside the frame at each corner
    int sweeps = 20;        // at most, per projection onto a frame's crop (warm-started: 1-3 suffice)
    // Held frames (the lock's) add held_anchor * |move|^2 (px^2) to the energy:
    // they stay put but where the crop forced the held view to move, and
    // there the move is smoothed. 0.03: the hovers' shake 0.137 -> 0.092,
    // 0.196 -> 0.118, 0.230 -> 0.159 px with their views as near the camera's
    // mean as held (docs/camera_path.md, "Held frames"; measured with the
    // angle at the corners' weight: 0.070 and 0.109 px on the first and the
    // third since).
    double held_anchor = 0.03;
};

// Moves x, y and the angle of `intended` (views: the camera's own, the same
// length) inside each frame's crop for the zoom limit limits[k], per shot
// (shots: the first frame of each). Frames whose intended view already shows
// a border stay where they are; a frame whose move would pass the crop (the
// room is linearised in the angle) is moved less, as far as fits. Returns the
// largest move, px (the angle as the picture's RMS arc).
// Frames with held[k] != 0 (held empty: none) are the lock's, whose constant
// view is the point: they are anchored to the plan (held_anchor). Left free, a
// hover's view drifted 1.46 px from its first frame on average, against 1.14
// px held.
double refine_shake(const std::vector<Similarity>& views, std::vector<Similarity>& intended,
                    const std::vector<size_t>& shots, const std::vector<double>& limits, int width, int height,
                    const std::vector<uint8_t>& held = {}, const ShakeRefinementParams& p = {});

// The objective above on one signal (exposed for the tests).
double high_pass_energy(const std::vector<double>& c, int half_window);

}  // namespace aerostab
