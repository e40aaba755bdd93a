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

// Whether `intended`, moved by (log-scale, angle, x, y) offsets, keeps the crop of `zoom` inside `view`'s frame.
auto fits_moved(const Similarity& view, const Similarity& intended, double zoom, int width, int height) {
    return [=](double ds, double da, double dx, double dy) {
        const Similarity v = Similarity::from_params(intended.scale() * std::exp(ds), intended.angle() + da,
                                                     intended.tx + dx, intended.ty + dy);
        return required_zoom(v.inverse().after(view), width, height) <= zoom + 1e-9;
    };
}

// The x and y ranges of a view that fits (fits_with(0, 0, 0, 0)).
template <class Fits>
std::pair<AxisRange, AxisRange> shift_ranges(const Fits& fits_with) {
    return {fitting_range([&](double t) { return fits_with(0, 0, t, 0); }, 1.0),
            fitting_range([&](double t) { return fits_with(0, 0, 0, t); }, 1.0)};
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

CropRoom crop_room(const Similarity& view, const Similarity& intended, double zoom, int width, int height) {
    const auto fits_with = fits_moved(view, intended, zoom, width, height);
    if (!fits_with(0, 0, 0, 0)) return {{kNaN, kNaN}, {kNaN, kNaN}, {kNaN, kNaN}, {kNaN, kNaN}};
    const double r = std::hypot(width, height) * 0.5;
    const auto [x, y] = shift_ranges(fits_with);
    const AxisRange a = fitting_range([&](double t) { return fits_with(0, t, 0, 0); }, 1.0 / r);
    const AxisRange l = fitting_range([&](double t) { return fits_with(t, 0, 0, 0); }, 1.0 / r);
    return {x, y, a, l};
}

std::pair<AxisRange, AxisRange> shift_room(const Similarity& view, const Similarity& intended, double zoom, int width,
                                           int height) {
    const auto fits_with = fits_moved(view, intended, zoom, width, height);
    if (!fits_with(0, 0, 0, 0)) return {{kNaN, kNaN}, {kNaN, kNaN}};
    return shift_ranges(fits_with);
}

}  // namespace aerostab
