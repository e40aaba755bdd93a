#include "aerostab/zoom.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aerostab {

double required_zoom(const Similarity& correction, int width, int height) {
    // An output point q (centred) comes from input point p = C^-1(q / z)
    //   = (1/z) R q + t. Each coordinate bound |p| <= h is linear in 1/z.
    const Similarity inv = correction.inverse();
    const double hx = (width - 1) * 0.5, hy = (height - 1) * 0.5;
    const double slack_x[2] = {hx - inv.tx, hx + inv.tx};  // room towards +x and -x
    const double slack_y[2] = {hy - inv.ty, hy + inv.ty};
    const double inf = std::numeric_limits<double>::infinity();
    if (slack_x[0] <= 0 || slack_x[1] <= 0 || slack_y[0] <= 0 || slack_y[1] <= 0) return inf;
    double z = 1.0;
    const double cx[4] = {-hx, hx, hx, -hx}, cy[4] = {-hy, -hy, hy, hy};
    for (int i = 0; i < 4; ++i) {
        const double rx = inv.a * cx[i] - inv.b * cy[i];  // R q without translation
        const double ry = inv.b * cx[i] + inv.a * cy[i];
        z = std::max(z, rx > 0 ? rx / slack_x[0] : -rx / slack_x[1]);
        z = std::max(z, ry > 0 ? ry / slack_y[0] : -ry / slack_y[1]);
    }
    return z;
}

bool crop_fits(const Similarity& view, const Similarity& intended, double zoom, int width, int height) {
    return required_zoom(intended.inverse().after(view), width, height) <= zoom + 1e-9;
}

}  // namespace aerostab

namespace aerostab {

namespace {

// [lo, hi] of offsets t with fits(t), around t = 0 (which fits), to 1e-4 of `scale`.
template <class Fits>
AxisRange fitting_range(Fits fits, double scale) {
    auto edge = [&](double dir) {
        double in = 0.0, out = scale;
        while (fits(dir * out) && out < 64 * scale) in = out, out *= 2;
        if (fits(dir * out)) return dir * out;
        for (int i = 0; i < 40 && out - in > 1e-4 * scale; ++i) {
            const double mid = 0.5 * (in + out);
            (fits(dir * mid) ? in : out) = mid;
        }
        return dir * in;
    };
    return {edge(-1.0), edge(1.0)};
}

}  // namespace

CropRoom crop_room(const Similarity& view, const Similarity& intended, double zoom, int width, int height) {
    const double s = intended.scale(), angle = intended.angle();
    auto fits_with = [&](double ds, double da, double dx, double dy) {
        const Similarity v = Similarity::from_params(s * std::exp(ds), angle + da, intended.tx + dx, intended.ty + dy);
        return crop_fits(view, v, zoom, width, height);
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!fits_with(0, 0, 0, 0)) return {{nan, nan}, {nan, nan}, {nan, nan}, {nan, nan}};
    const double r = std::hypot(width, height) * 0.5;
    const AxisRange x = fitting_range([&](double t) { return fits_with(0, 0, t, 0); }, 1.0);
    const AxisRange y = fitting_range([&](double t) { return fits_with(0, 0, 0, t); }, 1.0);
    const AxisRange a = fitting_range([&](double t) { return fits_with(0, t, 0, 0); }, 1.0 / r);
    const AxisRange l = fitting_range([&](double t) { return fits_with(t, 0, 0, 0); }, 1.0 / r);
    return {x, y, a, l};
}

CropPolytope crop_polytope(const Similarity& view, const Similarity& intended, double zoom, int width, int height,
                           double arm, double margin) {
    // Input point of output corner q: p = V^-1(I(q / z)), V the view, I the
    // intended map moved by d. Exactly linear in dx, dy; the angle's column is
    // a central difference over +-0.5 px of arc (its curvature is below
    // 1e-4 px within the few px the room allows).
    const double hx = (width - 1) * 0.5, hy = (height - 1) * 0.5;
    const double qx[4] = {-hx, hx, hx, -hx}, qy[4] = {-hy, -hy, hy, hy};
    const Similarity back = view.inverse();
    auto corners = [&](double dx, double dy, double darc, double out[8]) {
        const Similarity moved = Similarity::from_params(intended.scale(), intended.angle() + darc / arm,
                                                         intended.tx + dx, intended.ty + dy);
        const Similarity m = back.after(moved);
        for (int i = 0; i < 4; ++i) {
            const cv::Point2d p = m.apply({qx[i] / zoom, qy[i] / zoom});
            out[2 * i] = p.x, out[2 * i + 1] = p.y;
        }
    };
    double at[8], ax[8], ay[8], ap[8], am[8];
    corners(0, 0, 0, at);
    corners(1, 0, 0, ax);
    corners(0, 1, 0, ay);
    corners(0, 0, 0.5, ap);
    corners(0, 0, -0.5, am);
    CropPolytope poly;
    for (int j = 0; j < 8; ++j) {
        const double g[3] = {ax[j] - at[j], ay[j] - at[j], ap[j] - am[j]};
        const double half = (j % 2 ? hy : hx) - margin;
        for (int side = 0; side < 2; ++side) {
            const double sign = side ? -1.0 : 1.0;  // p <= half, then -p <= half
            auto& row = poly.rows[2 * j + side];
            for (int c = 0; c < 3; ++c) row.a[c] = sign * g[c];
            row.b = half - sign * at[j];
        }
    }
    return poly;
}

}  // namespace aerostab
