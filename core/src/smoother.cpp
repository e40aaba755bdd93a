#include "aerostab/smoother.hpp"

#include <algorithm>
#include <cmath>

#include "aerostab/camera_path.hpp"

namespace aerostab {

std::vector<double> extend(const std::vector<double>& s, long half) {
    const long n = static_cast<long>(s.size());
    std::vector<double> out(n + 2 * half);
    if (n == 0) return out;
    // Straight line fitted to the first/last `fit` samples: reflecting about
    // it (rather than about the end sample, which carries its own shake)
    // keeps a pan straight and does not pin the path to a shaken end frame.
    const long fit = std::min(n, std::max(2L, half + 1));
    auto line = [&](long from, long count, double& value_at_from, double& slope) {
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (long i = 0; i < count; ++i) {
            const double y = s[from + i];
            sx += i; sy += y; sxx += double(i) * i; sxy += i * y;
        }
        const double d = count * sxx - sx * sx;
        slope = count > 1 && d != 0 ? (count * sxy - sx * sy) / d : 0.0;
        value_at_from = (sy - slope * sx) / count;
    };
    double a0, k0, a1, k1;
    line(0, fit, a0, k0);
    line(n - fit, fit, a1, k1);
    const double end_value = a1 + k1 * (fit - 1);  // the line's value at sample n-1
    for (long i = 0; i < n; ++i) out[half + i] = s[i];
    for (long j = 1; j <= half; ++j) {
        // Before the start: odd reflection about the fitted line, or the line itself past the clip's length.
        out[half - j] = j < n ? 2.0 * a0 - s[j] : a0 - k0 * j;
        out[half + n - 1 + j] = j < n ? 2.0 * end_value - s[n - 1 - j] : end_value + k1 * j;
    }
    return out;
}

std::vector<Similarity> Smoother::smooth_path(const std::vector<Similarity>& views) const {
    PathSignals p = to_signals(views);
    p.log_scale = smooth(p.log_scale);
    p.angle = smooth(p.angle);
    p.x = smooth(p.x);
    p.y = smooth(p.y);
    return from_signals(p);
}

std::vector<Similarity> Smoother::smooth_path(const std::vector<Similarity>& views,
                                              const std::vector<size_t>& shot_starts) const {
    std::vector<Similarity> out;
    out.reserve(views.size());
    for (size_t i = 0; i < shot_starts.size(); ++i) {
        const size_t a = shot_starts[i];
        const size_t b = i + 1 < shot_starts.size() ? shot_starts[i + 1] : views.size();
        if (a != out.size() || b <= a || b > views.size()) return smooth_path(views);  // not a partition: one shot
        const auto shot = smooth_path(std::vector<Similarity>(views.begin() + a, views.begin() + b));
        out.insert(out.end(), shot.begin(), shot.end());
    }
    return out.size() == views.size() ? out : smooth_path(views);
}

std::vector<double> MedianSmoother::smooth(const std::vector<double>& s) const {
    const long n = static_cast<long>(s.size());
    const std::vector<double> e = extend(s, radius_);
    std::vector<double> out(n), win(2 * radius_ + 1);
    for (long i = 0; i < n; ++i) {
        for (long j = 0; j <= 2 * radius_; ++j) win[j] = e[i + j];
        std::nth_element(win.begin(), win.begin() + radius_, win.end());
        out[i] = win[radius_];
    }
    return out;
}

std::vector<double> GaussianSmoother::smooth(const std::vector<double>& s) const {
    const long n = static_cast<long>(s.size());
    if (radius_ <= 0 || n == 0) return s;
    const double sigma = radius_ / 2.0;
    const long half = static_cast<long>(std::ceil(1.5 * radius_));
    std::vector<double> w(2 * half + 1);
    double total = 0.0;
    for (long j = -half; j <= half; ++j) total += w[j + half] = std::exp(-0.5 * j * j / (sigma * sigma));
    for (auto& x : w) x /= total;
    const std::vector<double> e = extend(s, half);
    std::vector<double> out(n);
    for (long i = 0; i < n; ++i) {
        double acc = 0.0;
        for (long j = 0; j <= 2 * half; ++j) acc += w[j] * e[i + j];
        out[i] = acc;
    }
    return out;
}

std::vector<double> MedianGaussianSmoother::smooth(const std::vector<double>& s) const {
    return gauss_.smooth(median_.smooth(s));
}

std::unique_ptr<Smoother> make_smoother(const std::string& name, int radius) {
    if (radius < 0) return nullptr;
    if (name == "median") return std::make_unique<MedianSmoother>(radius);
    if (name == "gaussian") return std::make_unique<GaussianSmoother>(radius);
    if (name == "median+gaussian") return std::make_unique<MedianGaussianSmoother>(radius);
    return nullptr;
}

}  // namespace aerostab
