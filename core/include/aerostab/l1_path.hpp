// l1_path.hpp — the L1-optimal camera path (Grundmann, Kwatra and Essa,
// "Auto-directed video stabilization with robust L1 optimal camera paths",
// CVPR 2011), for the 4-parameter similarity path of camera_path.hpp.
//
// Minimizes  sum_k  w1 |D1 p| + w2 |D2 p| + w3 |D3 p|  over the intended path p
// (per axis: x, y, angle, log-scale; angle and log-scale are taken at the
// frame's half diagonal, so every axis is in corner pixels), subject to the
// crop window of the given zoom staying inside every frame. The result is made
// of constant, linear and parabolic pieces: a hover is held still, a pan runs
// at a constant rate, and the path moves only as much as the crop requires.
// Solved with COIN-OR Clp, over overlapping windows of frames so time and
// memory grow linearly with the clip.
#pragma once

#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

struct L1PathParams {
    // Grundmann et al.'s weights: constant pieces first, smooth joints (D3).
    double w1 = 10.0, w2 = 1.0, w3 = 100.0;
    // Relative cost of each axis (x, y, angle, log-scale), all in corner px.
    double axis_weight[4] = {1.0, 1.0, 1.0, 1.0};
    // A pull towards the measured path, per axis: among paths of equal
    // smoothness, the one nearest the camera (centred in the crop room).
    // Scale is pulled hard and bounded: a smaller view always fits the crop
    // (it is a zoom-in), so without them the LP buys room with magnification.
    double pull[4] = {0.01, 0.01, 0.01, 1.0};
    double scale_bound = 0.3;  // |log-scale deviation| <= scale_bound * log(zoom), at least 0.002
    // Largest deviation from the measured path per axis, in the LP's units
    // (px; angle and log-scale at the half diagonal); 0 = only the crop limits.
    double max_correction[4] = {0.0, 0.0, 0.0, 0.0};
    // Frames per LP and how many of them are kept before the next window
    // starts (the rest is solved again with the next window's look-ahead).
    int window = 150;
    int keep = 100;
    // Room kept from the frame edge, px: covers the linearization of the
    // rotation and scale terms.
    double margin_px = 0.3;
};

struct L1PathStats {
    int solves = 0;       // LPs solved
    int failed = 0;       // LPs the solver did not finish (the window keeps the measured path)
    double seconds = 0.0; // solver wall time
};

// The windows' LP bases (Clp status arrays), one per window in solving
// order: kept by a solve and used by the next solve of the same path with
// another crop (render_plan's re-plan), which then starts warm.
struct L1WarmStart {
    std::vector<std::vector<unsigned char>> bases;
};

// The intended path for `views` (camera_path.hpp's W_k) inside the crop of
// `zoom` (>= 1) on a width x height frame, shot by shot (shot_starts as
// camera_path's shot_starts). `hold` (empty, or one value per frame >= 0) raises
// the D1 weight of a frame by that factor: spans to be held still (lock).
// `frame_zoom` (empty, or one value per frame >= zoom) is a frame's own crop
// where it differs from `zoom` (a held view's overscan, render_plan.cpp).
// `warm` (optional) carries the LP bases from one solve to the next.
std::vector<Similarity> l1_smooth_path(const std::vector<Similarity>& views, const std::vector<size_t>& shot_starts,
                                       int width, int height, double zoom, const L1PathParams& params,
                                       const std::vector<double>& hold = {}, L1PathStats* stats = nullptr,
                                       const std::vector<double>& frame_zoom = {}, L1WarmStart* warm = nullptr);

}  // namespace aerostab
