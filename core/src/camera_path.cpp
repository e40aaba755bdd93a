#include "aerostab/camera_path.hpp"

#include <cmath>

namespace aerostab {

namespace {

Similarity scaled_params(const Similarity& m, double f) {
    return Similarity::from_params(std::exp(f * std::log(m.scale())), f * m.angle(), f * m.tx, f * m.ty);
}

}  // namespace

std::vector<Similarity> usable_motions(const std::vector<FrameRecord>& frames) {
    const long n = static_cast<long>(frames.size());
    std::vector<Similarity> m(n);
    std::vector<char> known(n, 0);
    auto flag = [&](long i, uint32_t f) { return (frames[i].flags & f) != 0; };
    auto starts = [&](long i) { return flag(i, kFlagFirst | kFlagCut); };
    for (long i = 0; i < n; ++i) {
        if (starts(i)) { known[i] = 1; continue; }  // identity: nothing before it to move from
        if (flag(i, kFlagFailed)) continue;
        if (!flag(i, kFlagBridge)) { m[i] = frames[i].motion(); known[i] = 1; continue; }
        // A bridge spans the blank frames before it: each gets an equal share
        // of it, and the bridge frame the rest, so the path is exact at both ends.
        long g = 1;
        while (i - g >= 0 && flag(i - g, kFlagBlank) && !starts(i - g)) ++g;
        const Similarity b = frames[i].motion(), root = scaled_params(b, 1.0 / g);
        Similarity done;
        for (long j = i - g + 1; j < i; ++j) {
            m[j] = root;
            known[j] = 1;
            done = root.after(done);
        }
        m[i] = b.after(done.inverse());
        known[i] = 1;
    }
    for (long i = 0; i < n; ++i) {
        if (known[i]) continue;
        // The nearest measured motions within the same shot.
        long lo = i - 1, hi = i + 1;
        while (lo >= 0 && !known[lo]) --lo;
        while (hi < n && !known[hi]) ++hi;
        if (lo >= 0 && starts(lo)) lo = -1;
        if (hi < n && starts(hi)) hi = n;
        // The mean of the neighbours' parameters: a pan continues through a
        // blurred frame instead of stopping for one frame.
        double s = 0, a = 0, x = 0, y = 0;
        int k = 0;
        for (long j : {lo, hi}) {
            if (j < 0 || j >= n) continue;
            s += std::log(m[j].scale()); a += m[j].angle(); x += m[j].tx; y += m[j].ty; ++k;
        }
        if (k) m[i] = Similarity::from_params(std::exp(s / k), a / k, x / k, y / k);
    }
    return m;
}

std::vector<size_t> shot_starts(const std::vector<FrameRecord>& frames) {
    std::vector<size_t> starts;
    if (!frames.empty()) starts.push_back(0);
    for (size_t k = 1; k < frames.size(); ++k)
        if (frames[k].flags & kFlagCut) starts.push_back(k);
    return starts;
}

std::vector<Similarity> accumulate_views(const std::vector<Similarity>& motions) {
    std::vector<Similarity> v(motions.size());
    for (size_t k = 1; k < motions.size(); ++k) v[k] = v[k - 1].after(motions[k].inverse());
    return v;
}

std::vector<Similarity> corrections(const std::vector<Similarity>& views, const std::vector<Similarity>& intended) {
    std::vector<Similarity> c(views.size());
    for (size_t k = 0; k < views.size(); ++k) c[k] = intended[k].inverse().after(views[k]);
    return c;
}

PathSignals to_signals(const std::vector<Similarity>& views) {
    PathSignals s;
    const size_t n = views.size();
    s.log_scale.resize(n); s.angle.resize(n); s.x.resize(n); s.y.resize(n);
    double prev = 0.0;
    for (size_t k = 0; k < n; ++k) {
        s.log_scale[k] = std::log(views[k].scale());
        double a = views[k].angle();
        // Unwrap: keep the angle continuous across +-pi.
        if (k) a = prev + std::remainder(a - prev, 2.0 * M_PI);
        s.angle[k] = prev = a;
        s.x[k] = views[k].tx;
        s.y[k] = views[k].ty;
    }
    return s;
}

std::vector<Similarity> from_signals(const PathSignals& s) {
    std::vector<Similarity> v(s.x.size());
    for (size_t k = 0; k < v.size(); ++k)
        v[k] = Similarity::from_params(std::exp(s.log_scale[k]), s.angle[k], s.x[k], s.y[k]);
    return v;
}

}  // namespace aerostab
