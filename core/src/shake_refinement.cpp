#include "aerostab/shake_refinement.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "aerostab/camera_path.hpp"
#include "aerostab/zoom.hpp"

namespace aerostab {

namespace {

// Residuals r_k = c_k - mean of its window (h_k = min(h, k, n-1-k)) into r.
void residuals(const std::vector<double>& c, int h, std::vector<double>& r, std::vector<double>& sums) {
    const size_t n = c.size();
    sums.assign(n + 1, 0.0);
    for (size_t k = 0; k < n; ++k) sums[k + 1] = sums[k] + c[k];
    r.resize(n);
    for (size_t k = 0; k < n; ++k) {
        const size_t hk = std::min<size_t>({static_cast<size_t>(h), k, n - 1 - k});
        r[k] = c[k] - (sums[k + hk + 1] - sums[k - hk]) / static_cast<double>(2 * hk + 1);
    }
}

// Gradient of sum r_k^2: 2 r_j - sum over the windows k holding j of 2 r_k / (2 h_k + 1).
void gradient(const std::vector<double>& r, int h, std::vector<double>& g, std::vector<double>& spread) {
    const size_t n = r.size();
    spread.assign(n + 1, 0.0);
    for (size_t k = 0; k < n; ++k) {
        const size_t hk = std::min<size_t>({static_cast<size_t>(h), k, n - 1 - k});
        const double a = 2.0 * r[k] / static_cast<double>(2 * hk + 1);
        spread[k - hk] += a;
        spread[k + hk + 1] -= a;
    }
    g.resize(n);
    double run = 0.0;
    for (size_t j = 0; j < n; ++j) {
        run += spread[j];
        g[j] = 2.0 * r[j] - run;
    }
}

// Euclidean projection of d onto the polytope, by Hildreth's dual coordinate
// ascent (16 rows, 3 unknowns), warm-started from the multipliers of the
// frame's last projection: between FISTA steps the point moves little, so a
// few sweeps reach the projection.
void project(const CropPolytope& poly, double d[3], std::array<double, 16>& lambda, int sweeps) {
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 3; ++c) d[c] -= lambda[i] * poly.rows[i].a[c];
    for (int s = 0; s < sweeps; ++s) {
        double change = 0.0;
        for (int i = 0; i < 16; ++i) {
            const double* a = poly.rows[i].a;
            const double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            if (aa < 1e-12) continue;
            const double next = std::max(0.0, lambda[i] + (a[0] * d[0] + a[1] * d[1] + a[2] * d[2] - poly.rows[i].b) / aa);
            const double step = next - lambda[i];
            if (step == 0.0) continue;
            for (int c = 0; c < 3; ++c) d[c] -= step * a[c];
            lambda[i] = next;
            change = std::max(change, std::abs(step) * std::sqrt(aa));
        }
        if (change < 1e-7) break;
    }
}

// Projected FISTA on one shot: c[axis][j] offsets (x, y, arc) from the plan,
// frame j's room poly[j] (stay[j]: no room, c stays 0); held[j] adds
// anchor * c^2 to the energy (a held frame moves only where that pays).
void minimise(std::array<std::vector<double>, 3>& c, const std::array<std::vector<double>, 3>& base,
              const std::vector<CropPolytope>& poly, const std::vector<uint8_t>& stay,
              const std::vector<uint8_t>& held, double anchor, int h, int iterations, int sweeps) {
    const size_t n = c[0].size();
    std::vector<std::array<double, 16>> lambda(n);
    for (auto& l : lambda) l.fill(0.0);
    auto project_all = [&](std::array<std::vector<double>, 3>& v) {
        for (size_t j = 0; j < n; ++j) {
            if (stay[j]) {
                v[0][j] = v[1][j] = v[2][j] = 0.0;
                continue;
            }
            double d[3] = {v[0][j], v[1][j], v[2][j]};
            project(poly[j], d, lambda[j], sweeps);
            v[0][j] = d[0], v[1][j] = d[1], v[2][j] = d[2];
        }
    };
    // The energy is of the path (base + offset); the Hessian 2 (I - M)^T (I - M)
    // has norm <= 8 (M averages: |M| <= 1), the anchor's adds 2 anchor.
    if (std::none_of(held.begin(), held.end(), [](uint8_t v) { return v != 0; })) anchor = 0.0;  // no held frame: the plain step
    const double step = 1.0 / (8.0 + 2.0 * anchor);
    project_all(c);  // the margin may move a frame that only just fits
    std::array<std::vector<double>, 3> y = c, next = c;
    std::vector<double> path(n), r, g, sums, spread;
    double t = 1.0;
    for (int it = 0; it < iterations; ++it) {
        for (int ax = 0; ax < 3; ++ax) {
            for (size_t j = 0; j < n; ++j) path[j] = base[ax][j] + y[ax][j];
            residuals(path, h, r, sums);
            gradient(r, h, g, spread);
            for (size_t j = 0; j < n; ++j)
                next[ax][j] = y[ax][j] - step * (g[j] + (held[j] ? 2.0 * anchor * y[ax][j] : 0.0));
        }
        project_all(next);
        const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
        for (int ax = 0; ax < 3; ++ax) {
            for (size_t j = 0; j < n; ++j) y[ax][j] = next[ax][j] + (t - 1.0) / tn * (next[ax][j] - c[ax][j]);
            c[ax].swap(next[ax]);
        }
        t = tn;
    }
}

// Whether the frame can move at all with the margin kept: alone, x and y
// each have room for it (the rows without the margin, where d = 0 fits, give
// each axis an interval about 0). A crop that fills the frame on an axis
// (zoom 1, say) leaves none, and the frame stays where it is.
bool has_room(const CropPolytope& poly, double margin) {
    for (int c = 0; c < 2; ++c) {
        double lo = -HUGE_VAL, hi = HUGE_VAL;
        for (const auto& row : poly.rows) {
            const double b = row.b + margin;
            if (row.a[c] > 1e-9) hi = std::min(hi, b / row.a[c]);
            else if (row.a[c] < -1e-9) lo = std::max(lo, b / row.a[c]);
        }
        if (hi - lo < 2.0 * margin) return false;
    }
    return true;
}

}  // namespace

double high_pass_energy(const std::vector<double>& c, int half_window) {
    std::vector<double> r, sums;
    residuals(c, half_window, r, sums);
    double e = 0.0;
    for (double v : r) e += v * v;
    return e;
}

double refine_shake(const std::vector<Similarity>& views, std::vector<Similarity>& intended,
                    const std::vector<size_t>& shots, const std::vector<double>& limits, int width, int height,
                    const std::vector<uint8_t>& held, const ShakeRefinementParams& p) {
    const size_t n = intended.size();
    if (n < 3 || views.size() != n || limits.size() != n || p.half_window < 1 || p.iterations < 1) return 0.0;
    if ((!held.empty() && held.size() != n) || !(p.held_anchor >= 0.0)) return 0.0;
    const PathSignals s = to_signals(intended);
    double mean_zoom = 0.0;
    for (double z : limits) mean_zoom += z / static_cast<double>(n);
    // The output picture's RMS radius (every pixel alike), in the path's units (input px).
    const double arm = std::hypot(width - 1, height - 1) * 0.5 / std::sqrt(3.0) / mean_zoom;
    std::vector<CropPolytope> poly(n);
    std::vector<uint8_t> stay(n, 0);
    for (size_t k = 0; k < n; ++k) {
        // Frames whose planned view already shows a border, or that have no
        // room, stay where they are.
        stay[k] = !crop_fits(views[k], intended[k], limits[k], width, height);
        if (stay[k]) continue;
        poly[k] = crop_polytope(views[k], intended[k], limits[k], width, height, arm, p.margin);
        stay[k] = !has_room(poly[k], p.margin);
    }
    std::array<std::vector<double>, 3> base = {s.x, s.y, s.angle}, move;
    for (double& a : base[2]) a *= arm;
    for (auto& v : move) v.assign(n, 0.0);
    std::vector<size_t> starts = shots;
    if (starts.empty() || starts.front() != 0) starts.insert(starts.begin(), 0);
    starts.push_back(n);
    for (size_t i = 0; i + 1 < starts.size(); ++i) {
        const size_t a = std::min(starts[i], n), b = std::min(starts[i + 1], n);
        if (b < a + 3) continue;
        std::array<std::vector<double>, 3> c, shot_base;
        for (int ax = 0; ax < 3; ++ax) {
            c[ax].assign(b - a, 0.0);
            shot_base[ax].assign(base[ax].begin() + a, base[ax].begin() + b);
        }
        const std::vector<CropPolytope> shot_poly(poly.begin() + a, poly.begin() + b);
        const std::vector<uint8_t> shot_stay(stay.begin() + a, stay.begin() + b);
        std::vector<uint8_t> shot_held(b - a, 0);
        if (!held.empty()) std::copy(held.begin() + a, held.begin() + b, shot_held.begin());
        minimise(c, shot_base, shot_poly, shot_stay, shot_held, p.held_anchor, p.half_window, p.iterations, p.sweeps);
        for (int ax = 0; ax < 3; ++ax) std::copy(c[ax].begin(), c[ax].end(), move[ax].begin() + a);
    }
    // The room was linearised in the angle: each frame is checked exactly,
    // and a move that would pass the crop is shortened until it fits.
    double moved = 0.0;
    for (size_t k = 0; k < n; ++k) {
        if (stay[k]) continue;
        const double scale = intended[k].scale();
        auto at = [&](double t) {
            return Similarity::from_params(scale, s.angle[k] + t * move[2][k] / arm, s.x[k] + t * move[0][k],
                                           s.y[k] + t * move[1][k]);
        };
        auto fits = [&](double t) { return crop_fits(views[k], at(t), limits[k], width, height); };
        double t = 1.0;
        if (!fits(1.0)) {
            double in = 0.0, out = 1.0;
            for (int i = 0; i < 30; ++i) {
                const double mid = 0.5 * (in + out);
                (fits(mid) ? in : out) = mid;
            }
            t = in;
        }
        moved = std::max(moved, t * std::hypot(move[0][k], move[1][k], move[2][k]));
        intended[k] = at(t);
    }
    return moved;
}

}  // namespace aerostab
