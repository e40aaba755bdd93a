#include "aerostab/frame_difference.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "aerostab/box_geometry.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/robust_statistics.hpp"

namespace aerostab {

namespace {

// Component c of a connectedComponentsWithStats result, offset into frame pixels.
cv::Rect2d component_box(const cv::Mat& stats, int c, cv::Point offset) {
    return {double(stats.at<int>(c, cv::CC_STAT_LEFT) + offset.x), double(stats.at<int>(c, cv::CC_STAT_TOP) + offset.y),
            double(stats.at<int>(c, cv::CC_STAT_WIDTH)), double(stats.at<int>(c, cv::CC_STAT_HEIGHT))};
}

// The threshold of D from the ring around the seed (the background of this
// window), or from the whole window when the ring is small; none when too few pixels.
std::optional<double> ring_threshold(const MovingObjectParams& p, const cv::Mat& d, const cv::Mat& valid, const cv::Rect& window,
                      const cv::Rect2d& seed) {
    const cv::Rect2d inner = grow(seed, 2.0);
    std::vector<double> ring, all;
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
            if (!valid.at<uint8_t>(y, x)) continue;
            const double val = d.at<uint8_t>(y, x);
            all.push_back(val);
            if (!inside(inner, {x + window.x + 0.5, y + window.y + 0.5})) ring.push_back(val);
        }
    std::vector<double>& stat = ring.size() >= 30 ? ring : all;
    if (stat.size() < 20) return std::nullopt;
    return std::max(p.diff_min_level, robust_level(stat, p.diff_k));
}

// Chooses the component overlapping the seed most, and any other that lies
// mostly inside the seed: not a neighbour that merely touches it. The union
// of their boxes, false when none.
bool seed_components(const MovingObjectParams& p, const cv::Mat& stats, int nl, const cv::Rect& window,
                     const cv::Rect2d& seed, std::vector<char>& chosen, cv::Rect2d& box) {
    const cv::Rect2d touch = grow(seed, 1.0);
    chosen.assign(nl, 0);
    int best = -1;
    double best_overlap = 0.0;
    for (int c = 1; c < nl; ++c) {
        if (stats.at<int>(c, cv::CC_STAT_AREA) < p.diff_min_area) continue;
        const cv::Rect2d cb = component_box(stats, c, window.tl());
        const double ov = (cb & touch).area();
        if (ov <= 0) continue;
        if (ov > best_overlap) {
            best_overlap = ov;
            best = c;
        }
        if (ov >= 0.5 * cb.area()) chosen[c] = 1;
    }
    if (best > 0) chosen[best] = 1;
    bool any = false;
    for (int c = 1; c < nl; ++c) {
        if (!chosen[c]) continue;
        const cv::Rect2d cb = component_box(stats, c, window.tl());
        box = any ? unite(box, cb) : cb;
        any = true;
    }
    return any;
}

}  // namespace

void FrameHistory::push(const cv::Mat& gray, const cv::Matx33d& motion, bool motion_ok, int diff_max_lag) {
    const size_t hist_cap = static_cast<size_t>(2 * diff_max_lag + 1);
    if (!motion_ok) history_.clear();
    else if (!history_.empty()) history_.front().to_next = motion;
    Past now;
    cv::GaussianBlur(gray, now.gray, cv::Size(3, 3), 0.8);
    history_.push_front(std::move(now));
    while (history_.size() > hist_cap) history_.pop_back();
}

void FrameHistory::aligned_reference(int l, const cv::Rect& window, const cv::Rect2d& seed, int align, cv::Mat& ref,
                                     cv::Mat& valid) const {
    if (align <= 0) {
        warp_reference(l, window, ref, valid);
        return;
    }
    const cv::Rect big(window.x - align, window.y - align, window.width + 2 * align, window.height + 2 * align);
    cv::Mat bref, bvalid;
    warp_reference(l, big, bref, bvalid);
    const cv::Mat cur = history_[0].gray(window);
    cv::Mat ring(window.size(), CV_8U, cv::Scalar(255));
    ring(centres_inside(grow(seed, 2.0), window)).setTo(0);
    // Mean absolute difference over the ring at shift (dx, dy), offset by align; < 0: too few pixels.
    cv::Mat diff, m;
    auto cost = [&](int dx, int dy) {
        const cv::Rect r(dx, dy, window.width, window.height);
        cv::bitwise_and(ring, bvalid(r), m);
        if (cv::countNonZero(m) < 20) return -1.0;
        cv::absdiff(cur, bref(r), diff);
        return cv::mean(diff, m)[0];
    };
    // Descent from no shift over the 8 neighbours (the cost of a smoothed
    // texture is unimodal over a few pixels): about 20 shifts instead of all
    // 49. No shift is kept unless another is 5% better.
    cv::Point best(align, align);
    double best_cost = cost(align, align);
    if (best_cost < 0) {
        warp_reference(l, window, ref, valid);
        return;
    }
    best_cost *= 0.95;
    for (bool moved = true; moved;) {
        moved = false;
        const cv::Point at = best;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const cv::Point q(at.x + dx, at.y + dy);
                if ((!dx && !dy) || q.x < 0 || q.y < 0 || q.x > 2 * align || q.y > 2 * align) continue;
                const double c = cost(q.x, q.y);
                if (c >= 0 && c < best_cost) {
                    best_cost = c;
                    best = q;
                    moved = true;
                }
            }
    }
    const cv::Rect r(best.x, best.y, window.width, window.height);
    ref = bref(r).clone();
    valid = bvalid(r).clone();
}

void FrameHistory::difference(const cv::Rect& window, int l1, int l2, cv::Mat& d, cv::Mat& valid,
                              const cv::Rect2d& seed, int align) const {
    const cv::Mat cur = history_[0].gray(window);
    cv::Mat r1;
    aligned_reference(l1, window, seed, align, r1, valid);
    cv::absdiff(cur, r1, d);
    if (l2 > l1) {
        cv::Mat r2, v2, d2;
        aligned_reference(l2, window, seed, align, r2, v2);
        cv::absdiff(cur, r2, d2);
        d = cv::min(d, d2);
        valid &= v2;
    }
    d.setTo(0, valid == 0);
}

bool FrameHistory::diff_box(const MovingObjectParams& p, const cv::Rect2d& seed, double speed,
                            const std::vector<cv::Rect2d>& others, bool depth, cv::Rect2d& out, double& strength) const {
    const int avail = static_cast<int>(history_.size()) - 1;
    if (avail < 1) return false;
    const double side = std::max(seed.width, seed.height);
    // Objects are larger than the cluster of their keypoints: the lag moves
    // the object twice the seed's size (its ghosts then clear its current
    // position), as far as diff_max_lag allows. With depth, over long lags
    // the ground's registration drifts locally and the structure nearby moves.
    const int max_lag = depth ? std::min(p.diff_max_lag, p.parallax_diff_lag) : p.diff_max_lag;
    const int align = depth ? p.parallax_align : 0;
    const int want = std::clamp(static_cast<int>(std::ceil((2.0 * side + 4.0) / std::max(speed, 0.05))), 2, max_lag);
    const int l2 = std::min(2 * want, avail);
    const int l1 = std::max(1, std::min(want, l2 / 2));
    const double margin = std::max(8.0, side);
    const cv::Rect2d wd = grow(seed, margin) & cv::Rect2d(0, 0, size_.width, size_.height);
    const cv::Rect clipped = enclosing_pixels(wd) & cv::Rect(0, 0, size_.width, size_.height);
    if (clipped.width < 6 || clipped.height < 6) return false;

    cv::Mat d, valid;
    difference(clipped, l1, l2, d, valid, seed, align);
    const std::optional<double> level = ring_threshold(p, d, valid, clipped, seed);
    if (!level) return false;
    const double T = *level;
    cv::Mat mask = d > T;
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    if (!others.empty()) {  // clear the others' pixels, then put the seed's own back
        const cv::Rect own = centres_inside(grow(seed, 1.0), clipped);
        const cv::Mat kept = mask(own).clone();
        for (const cv::Rect2d& o : others) mask(centres_inside(o, clipped)).setTo(0);
        if (!own.empty()) {
            cv::Mat back = mask(own);
            kept.copyTo(back);
        }
    }
    cv::Mat labels, stats, centroids;
    const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<char> chosen;
    cv::Rect2d box;
    if (!seed_components(p, stats, nl, clipped, seed, chosen, box)) return false;
    // Texture that did not register is not an object: a box much larger than
    // the seed, or one filling the whole window, is refused.
    const double ref_side = std::max(side, 6.0);
    if (box.width > 2.5 * ref_side + 4 || box.height > 2.5 * ref_side + 4) return false;
    double sum = 0.0;
    int cnt = 0;
    for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x)
            if (chosen[labels.at<int>(y, x)] && labels.at<int>(y, x) > 0) {
                sum += d.at<uint8_t>(y, x);
                ++cnt;
            }
    strength = cnt ? sum / cnt / T : 0.0;
    out = box;
    return true;
}

void FrameHistory::warp_reference(int l, const cv::Rect& clipped, cv::Mat& ref, cv::Mat& valid) const {
    // Reference l frames back, warped into this window; invalid outside its frame.
    cv::Matx33d g = history_[1].to_next;
    for (int j = 2; j <= l; ++j) g = g * history_[j].to_next;
    // dst window pixel (u, v) -> frame pixel (u + ox, v + oy) -> reference pixel.
    const cv::Matx33d M = g.inv() * cv::Matx33d(1, 0, clipped.x, 0, 1, clipped.y, 0, 0, 1);
    const bool affine = std::fabs(M(2, 0)) < 1e-12 && std::fabs(M(2, 1)) < 1e-12;
    const cv::Mat ones(history_[l].gray.size(), CV_8U, cv::Scalar(255));
    if (affine) {  // the similarity case: the cheaper warp, same result
        const cv::Matx23d M2(M(0, 0) / M(2, 2), M(0, 1) / M(2, 2), M(0, 2) / M(2, 2), M(1, 0) / M(2, 2),
                             M(1, 1) / M(2, 2), M(1, 2) / M(2, 2));
        cv::warpAffine(history_[l].gray, ref, M2, clipped.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REPLICATE);
        cv::warpAffine(ones, valid, M2, clipped.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                       cv::Scalar(0));
    } else {
        cv::warpPerspective(history_[l].gray, ref, M, clipped.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            cv::BORDER_REPLICATE);
        cv::warpPerspective(ones, valid, M, clipped.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                            cv::BORDER_CONSTANT, cv::Scalar(0));
    }
}

namespace {

// The mean squared difference between `gray` over `t` and `ref` (which
// covers the frame's `origin`-based window around t) at every displacement
// up to `radius` px: costs.at<float>(radius + u.y, radius + u.x) compares
// I_k(x) with I_ref(x - u).
cv::Mat shift_costs(const cv::Mat& ref, cv::Point origin, const cv::Mat& gray, const cv::Rect& t, int radius) {
    const cv::Rect search(t.x - radius - origin.x, t.y - radius - origin.y, t.width + 2 * radius,
                          t.height + 2 * radius);
    cv::Mat r, costs;
    cv::matchTemplate(ref(search), gray(t), r, cv::TM_SQDIFF);
    // r(y, x): the template at (x - radius, y - radius) of the reference, i.e. u = (radius - x, radius - y).
    cv::flip(r, costs, -1);
    costs *= 1.0 / t.area();
    return costs;
}

}  // namespace

PatchMotion FrameHistory::patch_motion(const MovingObjectParams& p, const EpipoleFit& fit, int sign,
                                       const cv::Rect2d& box, double speed) const {
    if (!fit.ok) return PatchMotion::unknown;
    const int lag = std::min(p.chain_frames, static_cast<int>(history_.size()) - 1);
    if (lag < 1) return PatchMotion::unknown;
    const int radius = std::clamp(static_cast<int>(std::ceil(1.5 * speed * lag + 3.0)), 4, p.patch_max_radius);
    // The patch is the box grown by 2 px. Its displacement is taken against
    // the surroundings' own (the box grown by half its size, at least 8 px):
    // where the registration drifts (an orbit) the ground beside the patch is
    // off by as much, and only the rest is the patch's parallax or motion.
    const cv::Rect patch = enclosing_pixels(grow(box, 2.0));
    const cv::Rect around = enclosing_pixels(grow(grow(box, std::max(8.0, 0.5 * std::max(box.width, box.height))), 2.0));
    const cv::Rect search(around.x - radius, around.y - radius, around.width + 2 * radius, around.height + 2 * radius);
    if ((around & cv::Rect(0, 0, size_.width, size_.height)) != around || patch.width < 3 || patch.height < 3)
        return PatchMotion::unknown;  // the frame's edge
    cv::Mat ref, valid;
    warp_reference(lag, search, ref, valid);  // once: the patch's search lies inside the surroundings'
    if (cv::countNonZero(valid) < static_cast<int>(valid.total())) return PatchMotion::unknown;  // nor the reference's
    const cv::Mat& gray = history_[0].gray;
    cv::Point low;
    cv::minMaxLoc(shift_costs(ref, search.tl(), gray, around, radius), nullptr, nullptr, &low, nullptr);
    const cv::Point2d ring_shift(low.x - radius, low.y - radius);
    const cv::Point2d at(box.x + 0.5 * box.width, box.y + 0.5 * box.height);
    return classify_patch_motion(fit, sign, at, shift_costs(ref, search.tl(), gray, patch, radius), radius, p.epipole,
                                 ring_shift);
}

std::vector<ScanBlob> FrameHistory::scan(const MovingObjectParams& p, const std::vector<cv::Rect2d>& taken) const {
    std::vector<ScanBlob> out;
    const int L = p.scan_lag;
    if (L < 1 || static_cast<int>(history_.size()) <= 2 * L) return out;
    const cv::Rect all(0, 0, size_.width, size_.height);
    cv::Mat d, valid;
    difference(all, L, 2 * L, d, valid);
    cv::erode(valid, valid, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
    d.setTo(0, valid == 0);
    // Global level from a sample of the valid pixels.
    std::vector<double> sample;
    sample.reserve(static_cast<size_t>(size_.area() / 9 + 1));
    for (int y = 0; y < d.rows; y += 3)
        for (int x = 0; x < d.cols; x += 3)
            if (valid.at<uint8_t>(y, x)) sample.push_back(d.at<uint8_t>(y, x));
    if (sample.size() < 100) return out;
    const double T = std::max(p.diff_min_level, robust_level(sample, p.diff_k));
    // Edges: the registration error of any reference shows as |grad I| x error.
    const cv::Mat& cur = history_[0].gray;
    cv::Mat gx, gy, grad;
    cv::Sobel(cur, gx, CV_32F, 1, 0, 3, 0.125);
    cv::Sobel(cur, gy, CV_32F, 0, 1, 3, 0.125);
    cv::magnitude(gx, gy, grad);
    cv::dilate(grad, grad, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::Mat df;
    d.convertTo(df, CV_32F);
    cv::Mat mask = df > (grad * p.scan_edge + T);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::Mat labels, stats, centroids;
    const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<double> sum(static_cast<size_t>(nl), 0.0);
    for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x) {
            const int c = labels.at<int>(y, x);
            if (c > 0) sum[static_cast<size_t>(c)] += d.at<uint8_t>(y, x);
        }
    for (int c = 1; c < nl; ++c) {
        const int area = stats.at<int>(c, cv::CC_STAT_AREA);
        if (area < p.diff_min_area || area > p.scan_max_area) continue;
        const cv::Rect2d b = component_box(stats, c, {0, 0});
        if (b.width > p.scan_max_side || b.height > p.scan_max_side) continue;
        // Compact (people, small vehicles); thin strips are the edges of something larger.
        if (std::max(b.width, b.height) > 3.0 * std::min(b.width, b.height)) continue;
        // Not on the frame's edge (partly visible objects, warp borders).
        if (b.x < 2 || b.y < 2 || b.x + b.width > size_.width - 2 || b.y + b.height > size_.height - 2) continue;
        bool near = false;
        for (const auto& t : taken) near = near || (grow(t, 2.0) & b).area() > 0;
        if (near) continue;
        out.push_back({b, sum[static_cast<size_t>(c)] / area / T});
    }
    return out;
}

}  // namespace aerostab
