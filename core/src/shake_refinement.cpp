#include "aerostab/shake_refinement.hpp"

#include <algorithm>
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

// Projected FISTA on one signal inside [lo, hi] (c starts inside).
void minimise(std::vector<double>& c, const std::vector<double>& lo, const std::vector<double>& hi, int h,
              int iterations) {
    const size_t n = c.size();
    // The Hessian 2 (I - M)^T (I - M) has norm <= 8 (M averages: |M| <= 1).
    const double step = 1.0 / 8.0;
    std::vector<double> y = c, next(n), r, g, sums, spread;
    double t = 1.0;
    for (int it = 0; it < iterations; ++it) {
        residuals(y, h, r, sums);
        gradient(r, h, g, spread);
        for (size_t k = 0; k < n; ++k) next[k] = std::clamp(y[k] - step * g[k], lo[k], hi[k]);
        const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
        for (size_t k = 0; k < n; ++k) y[k] = next[k] + (t - 1.0) / tn * (next[k] - c[k]);
        c.swap(next);
        t = tn;
    }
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
                    const std::vector<uint8_t>& fixed, const ShakeRefinementParams& p) {
    const size_t n = intended.size();
    if (n < 3 || views.size() != n || limits.size() != n || p.half_window < 1 || p.iterations < 1) return 0.0;
    if (!fixed.empty() && fixed.size() != n) return 0.0;
    PathSignals s = to_signals(intended);
    std::vector<double> xlo(n), xhi(n), ylo(n), yhi(n);
    for (size_t k = 0; k < n; ++k) {
        const auto [room_x, room_y] = shift_room(views[k], intended[k], limits[k], width, height);
        const bool stay = !fixed.empty() && fixed[k];
        auto bound = [&](const AxisRange& a, double v, double& lo, double& hi) {
            if (stay || std::isnan(a.lo) || a.hi - a.lo < 2.0 * p.margin) {
                lo = hi = v;  // a border already shows, or no room: stay
                return;
            }
            lo = v + std::min(0.0, a.lo + p.margin), hi = v + std::max(0.0, a.hi - p.margin);
        };
        bound(room_x, s.x[k], xlo[k], xhi[k]);
        bound(room_y, s.y[k], ylo[k], yhi[k]);
    }
    const std::vector<double> x0 = s.x, y0 = s.y;
    std::vector<size_t> starts = shots;
    if (starts.empty() || starts.front() != 0) starts.insert(starts.begin(), 0);
    starts.push_back(n);
    for (size_t i = 0; i + 1 < starts.size(); ++i) {
        const size_t a = std::min(starts[i], n), b = std::min(starts[i + 1], n);
        if (b < a + 3) continue;
        auto run = [&](std::vector<double>& sig, const std::vector<double>& lo, const std::vector<double>& hi) {
            std::vector<double> c(sig.begin() + a, sig.begin() + b), l(lo.begin() + a, lo.begin() + b),
                u(hi.begin() + a, hi.begin() + b);
            minimise(c, l, u, p.half_window, p.iterations);
            std::copy(c.begin(), c.end(), sig.begin() + a);
        };
        run(s.x, xlo, xhi);
        run(s.y, ylo, yhi);
    }
    // Each axis's room holds the other axis where it was; moved together, a
    // corner may leave the frame. There the move is shortened until it fits.
    double moved = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const Similarity& v = intended[k];
        auto at = [&](double t) {
            return Similarity::from_params(v.scale(), v.angle(), x0[k] + t * (s.x[k] - x0[k]), y0[k] + t * (s.y[k] - y0[k]));
        };
        auto fits = [&](double t) { return required_zoom(at(t).inverse().after(views[k]), width, height) <= limits[k] + 1e-9; };
        double t = 1.0;
        if (!fits(1.0)) {
            double in = 0.0, out = 1.0;
            for (int i = 0; i < 30; ++i) {
                const double mid = 0.5 * (in + out);
                (fits(mid) ? in : out) = mid;
            }
            t = in;
        }
        moved = std::max(moved, t * std::hypot(s.x[k] - x0[k], s.y[k] - y0[k]));
        intended[k] = at(t);
    }
    return moved;
}

}  // namespace aerostab
