#include "aerostab/l1_path.hpp"

#include <ClpSimplex.hpp>
#include <ClpSolve.hpp>
#include <CoinPackedMatrix.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "aerostab/camera_path.hpp"

namespace aerostab {

namespace {

constexpr int kAxes = 4;  // x, y, angle * r, log-scale * r
constexpr int kCarry = 3; // frames of the previous window held fixed: D3 spans 4 frames
const double kInf = std::numeric_limits<double>::infinity();

// One linear program in the making: triplets, bounds, costs.
struct Lp {
    std::vector<int> rows, cols;
    std::vector<double> values, col_lo, col_hi, cost, row_lo, row_hi;

    int add_column(double lo, double hi, double c) {
        col_lo.push_back(lo), col_hi.push_back(hi), cost.push_back(c);
        return static_cast<int>(cost.size()) - 1;
    }
    int add_row(double lo, double hi) {
        row_lo.push_back(lo), row_hi.push_back(hi);
        return static_cast<int>(row_lo.size()) - 1;
    }
    void set(int row, int col, double v) {
        rows.push_back(row), cols.push_back(col), values.push_back(v);
    }
};

// The measured path of a shot as LP units (corner px on every axis).
struct Signals {
    std::vector<double> axis[kAxes];
};

Signals to_units(const PathSignals& s, size_t a, size_t b, double r) {
    Signals u;
    for (size_t k = a; k < b; ++k) {
        u.axis[0].push_back(s.x[k]);
        u.axis[1].push_back(s.y[k]);
        u.axis[2].push_back(s.angle[k] * r);
        u.axis[3].push_back(s.log_scale[k] * r);
    }
    return u;
}

// Coefficients of the finite differences D1, D2, D3.
const std::vector<double> kDiff[3] = {{-1, 1}, {1, -2, 1}, {-1, 3, -3, 1}};

struct Window {
    size_t first = 0, count = 0;  // shot-local frames [first, first + count)
    size_t fixed = 0;             // leading frames whose deviation is given (carried over)
};

// Solves one window. dev[a][k] is the deviation of the intended path from
// the measured one (shot-local k); the window's fixed frames are read from
// it, its other frames written. Returns false when Clp does not finish.
bool solve_window(const Window& w, const Signals& c, const std::vector<Similarity>& views, size_t shot_first,
                  double hx, double hy, double zoom, double r, const L1PathParams& p,
                  const std::vector<double>& hold, const std::vector<double>& frame_zoom,
                  std::vector<double> (&dev)[kAxes], std::vector<unsigned char>* basis) {
    Lp lp;
    const size_t n = w.count;
    const double scale_room = std::max(0.002, p.scale_bound * std::log(zoom));
    std::vector<int> var[kAxes];
    for (int a = 0; a < kAxes; ++a) {
        for (size_t j = 0; j < n; ++j) {
            const size_t k = w.first + j;
            const bool fixed = j < w.fixed;
            double lo = -kInf, hi = kInf;
            if (a == 3) hi = scale_room * r, lo = -hi;
            if (p.max_correction[a] > 0.0) hi = std::min(hi, p.max_correction[a]), lo = -hi;
            if (fixed) lo = hi = dev[a][k];
            var[a].push_back(lp.add_column(lo, hi, 0.0));
        }
    }
    // |D_m p| <= e with p = c + dev:  +-(D dev) - e <= -+(D c).
    const double weight[3] = {p.w1, p.w2, p.w3};
    for (int a = 0; a < kAxes; ++a) {
        for (int m = 0; m < 3; ++m) {
            const std::vector<double>& d = kDiff[m];
            for (size_t j = 0; j + d.size() <= n; ++j) {
                if (j + d.size() <= w.fixed) continue;  // all fixed: a constant
                double dc = 0.0;
                for (size_t i = 0; i < d.size(); ++i) dc += d[i] * c.axis[a][w.first + j + i];
                double gain = 1.0;
                if (m == 0 && !hold.empty()) gain = std::max(1.0, hold[shot_first + w.first + j]);
                // D dev + D c = e+ - e-, e+- >= 0, cost on both: one equality row.
                const double cost = weight[m] * p.axis_weight[a] * gain;
                const int ep = lp.add_column(0.0, kInf, cost), en = lp.add_column(0.0, kInf, cost);
                const int row = lp.add_row(-dc, -dc);
                for (size_t i = 0; i < d.size(); ++i) lp.set(row, var[a][j + i], d[i]);
                lp.set(row, ep, -1.0);
                lp.set(row, en, 1.0);
            }
        }
        // The pull towards the measured path: pull[a] * |dev|.
        if (p.pull[a] > 0.0) {
            for (size_t j = w.fixed; j < n; ++j) {
                const int ep = lp.add_column(0.0, kInf, p.pull[a] * p.axis_weight[a]);
                const int en = lp.add_column(0.0, kInf, p.pull[a] * p.axis_weight[a]);
                const int row = lp.add_row(0.0, 0.0);
                lp.set(row, var[a][j], 1.0), lp.set(row, ep, -1.0), lp.set(row, en, 1.0);
            }
        }
    }
    // The crop window's corners u stay inside frame k: D_k(u) = W_k^-1 V_k u,
    // linearized in the deviation (see l1_path.hpp).
    const double m = std::min(p.margin_px, 0.25 * std::min(hx - hx / zoom, hy - hy / zoom));  // feasible at zoom 1
    for (size_t j = w.fixed; j < n; ++j) {
        const size_t k = shot_first + w.first + j;
        const double zk = frame_zoom.empty() ? zoom : std::max(zoom, frame_zoom[k]);
        const double ux = hx / zk, uy = hy / zk;
        const Similarity& W = views[k];
        const double s2 = W.a * W.a + W.b * W.b;
        const double m00 = W.a / s2, m01 = W.b / s2, m10 = -W.b / s2, m11 = W.a / s2;
        for (int sx = -1; sx <= 1; sx += 2) {
            for (int sy = -1; sy <= 1; sy += 2) {
                const double cx = sx * ux, cy = sy * uy;
                const int rx = lp.add_row(-hx + m - cx, hx - m - cx);
                lp.set(rx, var[0][j], m00), lp.set(rx, var[1][j], m01);
                lp.set(rx, var[2][j], -cy / r), lp.set(rx, var[3][j], cx / r);
                const int ry = lp.add_row(-hy + m - cy, hy - m - cy);
                lp.set(ry, var[0][j], m10), lp.set(ry, var[1][j], m11);
                lp.set(ry, var[2][j], cx / r), lp.set(ry, var[3][j], cy / r);
            }
        }
    }
    const CoinPackedMatrix matrix(true, lp.rows.data(), lp.cols.data(), lp.values.data(),
                                  static_cast<CoinBigIndex>(lp.values.size()));
    ClpSimplex model;
    model.setLogLevel(0);
    model.loadProblem(matrix, lp.col_lo.data(), lp.col_hi.data(), lp.cost.data(), lp.row_lo.data(),
                      lp.row_hi.data());
    // The interior-point method (with crossover to a vertex) is 2-3x faster
    // than either simplex here: the L1 terms make the LP highly degenerate.
    const size_t size = static_cast<size_t>(model.numberRows() + model.numberColumns());
    if (basis && basis->size() == size) {
        // The same LP with other bounds: the last basis is still dual
        // feasible, so the dual simplex starts next to the optimum.
        model.copyinStatus(basis->data());
        model.dual();
    } else {
        ClpSolve how;
        how.setSolveType(ClpSolve::useBarrier);
        model.initialSolve(how);
    }
    if (!model.isProvenOptimal()) return false;
    if (basis) basis->assign(model.statusArray(), model.statusArray() + size);
    const double* x = model.primalColumnSolution();
    for (int a = 0; a < kAxes; ++a)
        for (size_t j = w.fixed; j < n; ++j) dev[a][w.first + j] = x[var[a][j]];
    return true;
}

}  // namespace

std::vector<Similarity> l1_smooth_path(const std::vector<Similarity>& views, const std::vector<size_t>& shot_starts,
                                       int width, int height, double zoom, const L1PathParams& p,
                                       const std::vector<double>& hold, L1PathStats* stats,
                                       const std::vector<double>& frame_zoom, L1WarmStart* warm) {
    const auto t0 = std::chrono::steady_clock::now();
    L1PathStats local;
    const PathSignals s = to_signals(views);
    PathSignals out = s;
    const double hx = (width - 1) * 0.5, hy = (height - 1) * 0.5, r = std::hypot(hx, hy);
    const size_t window = static_cast<size_t>(std::max(8, p.window));
    const size_t keep = std::clamp<size_t>(static_cast<size_t>(std::max(1, p.keep)), 1, window - kCarry);
    std::vector<size_t> starts = shot_starts.empty() ? std::vector<size_t>{0} : shot_starts;
    for (size_t i = 0; i < starts.size(); ++i) {
        const size_t a = starts[i], b = i + 1 < starts.size() ? starts[i + 1] : views.size();
        if (b <= a || b > views.size()) continue;
        const Signals c = to_units(s, a, b, r);
        const size_t n = b - a;
        std::vector<double> dev[kAxes];
        for (auto& d : dev) d.assign(n, 0.0);
        for (size_t start = 0; start < n;) {
            Window w;
            w.first = start >= kCarry ? start - kCarry : 0;
            w.fixed = start - w.first;
            w.count = std::min(n, start + window) - w.first;
            const size_t end = w.first + w.count;
            std::vector<unsigned char>* basis = nullptr;
            if (warm) {
                if (warm->bases.size() <= static_cast<size_t>(local.solves)) warm->bases.resize(local.solves + 1);
                basis = &warm->bases[local.solves];
            }
            ++local.solves;
            if (!solve_window(w, c, views, a, hx, hy, std::max(1.0, zoom), r, p, hold, frame_zoom, dev, basis)) {
                ++local.failed;
                for (auto& d : dev) std::fill(d.begin() + start, d.begin() + end, 0.0);
            }
            start = end == n ? n : start + keep;
        }
        for (size_t k = 0; k < n; ++k) {
            out.x[a + k] += dev[0][k];
            out.y[a + k] += dev[1][k];
            out.angle[a + k] += dev[2][k] / r;
            out.log_scale[a + k] += dev[3][k] / r;
        }
    }
    local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = local;
    return from_signals(out);
}

}  // namespace aerostab
