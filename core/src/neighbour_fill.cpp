#include "aerostab/neighbour_fill.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "aerostab/border_filler.hpp"

namespace aerostab {

namespace {

constexpr int kTile = 32;           // luma pixels; even, so chroma tiles of 4:2:x planes align
constexpr float kCovered = 1e-3f;   // total weight above which a pixel counts as filled

// The output rectangle of plane g that luma rectangle r stands for.
cv::Rect plane_rect(const cv::Rect& r, const PlaneGeometry& g, cv::Size plane) {
    const int x0 = r.x / g.sub_x, y0 = r.y / g.sub_y;
    const int x1 = std::min(plane.width, (r.x + r.width + g.sub_x - 1) / g.sub_x);
    const int y1 = std::min(plane.height, (r.y + r.height + g.sub_y - 1) / g.sub_y);
    return {x0, y0, x1 - x0, y1 - y0};
}

// m with its output origin moved to (x, y): the warp of a sub-rectangle.
cv::Matx23d shifted(cv::Matx23d m, double x, double y) {
    m(0, 2) -= x;
    m(1, 2) -= y;
    return m;
}

// acc += c * img, per channel (c: one channel float, img: any 8/16-bit).
void accumulate(cv::Mat& acc, const cv::Mat& img, const cv::Mat& c) {
    cv::Mat f;
    img.convertTo(f, CV_MAKETYPE(CV_32F, img.channels()));
    if (img.channels() == 1) {
        acc += f.mul(c);
        return;
    }
    std::vector<cv::Mat> ch;
    cv::split(f, ch);
    for (auto& x : ch) x = x.mul(c);
    cv::Mat m;
    cv::merge(ch, m);
    acc += m;
}

// acc / total where total > kCovered, as the plane's type, into dst.
void normalise_into(const cv::Mat& acc, const cv::Mat& total, const cv::Mat& covered, cv::Mat& dst) {
    cv::Mat t;
    cv::max(total, kCovered, t);
    cv::Mat r;
    if (acc.channels() == 1) {
        r = acc / t;
    } else {
        std::vector<cv::Mat> ch;
        cv::split(acc, ch);
        for (auto& x : ch) x = x / t;
        cv::merge(ch, r);
    }
    cv::Mat typed;
    r.convertTo(typed, dst.type());
    typed.copyTo(dst, covered);
}

}  // namespace

void check_fill_params(const FillParams& p) {
    if (p.window < 0 || p.window > 60) throw std::invalid_argument("fill_window must be 0..60 frames");
    if (p.feather < 1 || p.feather > 256) throw std::invalid_argument("fill_feather must be 1..256 pixels");
    if (!(p.object_margin >= 0.0 && p.object_margin <= 1000.0))
        throw std::invalid_argument("fill_object_margin must be 0..1000 pixels");
    if (p.fallback != "extrapolate" && p.fallback != "replicate" && p.fallback != "black")
        throw std::invalid_argument("unknown fill_fallback '" + p.fallback + "' (extrapolate|replicate|black)");
}

NeighbourFill::NeighbourFill(const FillParams& p, std::vector<FillFrame> frames, int width, int height,
                             std::vector<PlaneGeometry> planes, int interpolation, bool future)
    : params_(p), frames_(std::move(frames)), width_(width), height_(height), planes_(std::move(planes)),
      packed_(planes_.empty()), interpolation_(interpolation), future_(future) {
    check_fill_params(p);
    if (width < 1 || height < 1) throw std::invalid_argument("frame size must be positive");
    base_weight_.create(height, width, CV_8U);
    const double f = params_.feather;
    for (int y = 0; y < height; ++y) {
        uint8_t* row = base_weight_.ptr<uint8_t>(y);
        const int dy = std::min(y + 1, height - y);
        for (int x = 0; x < width; ++x) {
            const int d = std::min(dy, std::min(x + 1, width - x));
            row[x] = static_cast<uint8_t>(std::lround(255.0 * std::min(1.0, d / f)));
        }
    }
}

cv::Mat NeighbourFill::weight_of(const FillFrame& fr, bool with_objects) const {
    if (!with_objects || fr.excluded.empty()) return base_weight_;
    cv::Mat w = base_weight_.clone();
    const double f = params_.feather, m = params_.object_margin;
    for (const cv::Rect2d& b : fr.excluded) {
        const double ex0 = b.x - m, ey0 = b.y - m, ex1 = b.x + b.width + m, ey1 = b.y + b.height + m;
        const int x0 = std::max(0, static_cast<int>(std::floor(ex0 - f))), y0 = std::max(0, static_cast<int>(std::floor(ey0 - f)));
        const int x1 = std::min(width_, static_cast<int>(std::ceil(ex1 + f))), y1 = std::min(height_, static_cast<int>(std::ceil(ey1 + f)));
        for (int y = y0; y < y1; ++y) {
            uint8_t* row = w.ptr<uint8_t>(y);
            const double cy = y + 0.5, dy = std::max({ey0 - cy, 0.0, cy - ey1});
            for (int x = x0; x < x1; ++x) {
                const double cx = x + 0.5, dx = std::max({ex0 - cx, 0.0, cx - ex1});
                const double d = std::hypot(dx, dy);
                const auto v = static_cast<uint8_t>(std::lround(255.0 * std::min(1.0, d / f)));
                row[x] = std::min(row[x], v);
            }
        }
    }
    return w;
}

cv::Matx23d NeighbourFill::map(int64_t from, int64_t to) const {
    const FillFrame& t = frames_[static_cast<size_t>(to)];
    if (from == to) return t.correction.to_pixel_affine(width_, height_);
    const Similarity s = t.correction.after(t.view.inverse().after(frames_[static_cast<size_t>(from)].view));
    return s.to_pixel_affine(width_, height_);
}

void NeighbourFill::push(const std::vector<cv::Mat>& planes, int64_t index) {
    if (index < 0 || index >= frame_count()) throw std::out_of_range("frame index outside the plan");
    if (planes.size() != (packed_ ? 1u : planes_.size())) throw std::invalid_argument("plane count differs");
    const int64_t keep = future_ ? 2 * params_.window : params_.window;
    ring_.erase(std::remove_if(ring_.begin(), ring_.end(),
                               [&](const Held& h) { return h.index == index || std::llabs(h.index - index) > keep; }),
                ring_.end());
    Held h;
    h.index = index;
    for (const cv::Mat& p : planes) h.planes.push_back(p.clone());
    h.weight = weight_of(frames_[static_cast<size_t>(index)], true);
    ring_.push_back(std::move(h));
}

const NeighbourFill::Held* NeighbourFill::find(int64_t k) const {
    for (const Held& h : ring_)
        if (h.index == k) return &h;
    return nullptr;
}

bool NeighbourFill::holds(int64_t k) const { return find(k) != nullptr; }

size_t NeighbourFill::ring_bytes() const {
    size_t n = 0;
    for (const Held& h : ring_) {
        for (const cv::Mat& p : h.planes) n += p.total() * p.elemSize();
        if (h.weight.data != base_weight_.data) n += h.weight.total();
    }
    return n + base_weight_.total();
}

void NeighbourFill::render(int64_t k, std::vector<cv::Mat>& out, cv::Mat* mask_out) const {
    const Held* cur = find(k);
    if (!cur) throw std::logic_error("frame " + std::to_string(k) + " is not in the fill ring");
    const size_t np = cur->planes.size();
    std::vector<PlaneGeometry> geo = planes_;
    if (packed_) {
        geo.assign(1, PlaneGeometry{});
        geo[0].black = BorderFiller::packed_black(cur->planes[0].channels());
    }
    out.resize(np);
    const cv::Size size(width_, height_);
    const cv::Matx23d mk = map(k, k);
    std::vector<cv::Size> psize(np);
    for (size_t i = 0; i < np; ++i) {
        psize[i] = packed_ ? size : plane_size(width_, height_, geo[i]);
        if (out[i].size() != psize[i] || out[i].type() != cur->planes[i].type())
            out[i].create(psize[i], cur->planes[i].type());
        cv::warpAffine(cur->planes[i], out[i], packed_ ? mk : plane_affine(mk, geo[i]), psize[i], interpolation_,
                       cv::BORDER_CONSTANT, geo[i].black);
    }
    // The current frame's weight: 255 well inside it, falling to 0 at and beyond its edges.
    cv::Mat a_cur;
    cv::warpAffine(base_weight_, a_cur, mk, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat mask(size, CV_8U, cv::Scalar(kMaskCurrent));

    // Sources other than the current frame: same shot, measured, within the window, nearest first.
    std::vector<const Held*> sources;
    const FillFrame& fk = frames_[static_cast<size_t>(k)];
    for (const Held& h : ring_) {
        if (h.index == k || std::llabs(h.index - k) > params_.window) continue;
        if (!future_ && h.index > k) continue;
        const FillFrame& fj = frames_[static_cast<size_t>(h.index)];
        if (fj.shot != fk.shot || !fj.usable) continue;
        sources.push_back(&h);
    }
    std::sort(sources.begin(), sources.end(), [k](const Held* a, const Held* b) {
        const int64_t da = std::llabs(a->index - k), db = std::llabs(b->index - k);
        return da != db ? da < db : a->index < b->index;  // ties: the past first
    });
    std::vector<cv::Matx23d> maps;
    for (const Held* h : sources) maps.push_back(map(h->index, k));

    // The rectangles to composite: runs of tiles in which the current frame's weight is below full.
    cv::Mat need = a_cur < 255;
    std::vector<cv::Rect> rects;
    for (int ty = 0; ty < height_; ty += kTile) {
        const int th = std::min(kTile, height_ - ty);
        int run = -1;
        for (int tx = 0; tx <= width_; tx += kTile) {
            bool needed = false;
            if (tx < width_) needed = cv::countNonZero(need(cv::Rect(tx, ty, std::min(kTile, width_ - tx), th))) > 0;
            if (needed && run < 0) run = tx;
            if (!needed && run >= 0) {
                rects.emplace_back(run, ty, std::min(tx, width_) - run, th);
                run = -1;
            }
        }
    }

    bool any_empty = false;
    cv::Mat empty_mask(size, CV_8U, cv::Scalar(0));
    for (const cv::Rect& r : rects) {
        cv::Mat trans(r.size(), CV_32F, cv::Scalar(1.0f));
        std::vector<cv::Mat> acc(np);
        std::vector<cv::Rect> pr(np);
        for (size_t i = 0; i < np; ++i) {
            pr[i] = packed_ ? r : plane_rect(r, geo[i], psize[i]);
            acc[i] = cv::Mat::zeros(pr[i].size(), CV_MAKETYPE(CV_32F, cur->planes[i].channels()));
        }
        cv::Mat a, c, cp, warped;
        const auto add = [&](const Held& h, const cv::Matx23d& m) {
            cv::warpAffine(h.weight, a, shifted(m, r.x, r.y), r.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                           cv::Scalar(0));
            double amax = 0;
            cv::minMaxLoc(a, nullptr, &amax);
            if (amax <= 0) return;
            a.convertTo(c, CV_32F, 1.0 / 255);
            c = c.mul(trans);
            trans -= c;
            for (size_t i = 0; i < np; ++i) {
                const cv::Matx23d pm = packed_ ? m : plane_affine(m, geo[i]);
                cv::warpAffine(h.planes[i], warped, shifted(pm, pr[i].x, pr[i].y), pr[i].size(), interpolation_,
                               cv::BORDER_REPLICATE);
                if (pr[i].size() == r.size()) cp = c;
                else cv::resize(c, cp, pr[i].size(), 0, 0, cv::INTER_AREA);
                accumulate(acc[i], warped, cp);
            }
        };
        add(*cur, mk);
        for (size_t s = 0; s < sources.size(); ++s) {
            double tmax = 0;
            cv::minMaxLoc(trans, nullptr, &tmax);
            if (tmax < 1e-3) break;
            add(*sources[s], maps[s]);
        }
        cv::Mat total = 1.0f - trans;
        cv::Mat covered = total > kCovered;
        for (size_t i = 0; i < np; ++i) {
            cv::Mat t, cov;
            if (pr[i].size() == r.size()) {
                t = total;
                cov = covered;
            } else {
                cv::resize(total, t, pr[i].size(), 0, 0, cv::INTER_AREA);
                cov = t > kCovered;
            }
            cv::Mat dst = out[i](pr[i]);
            normalise_into(acc[i], t, cov, dst);
        }
        cv::Mat m = mask(r);
        m.setTo(kMaskFilled, a_cur(r) == 0);
        m.setTo(kMaskEmpty, ~covered);
        if (cv::countNonZero(~covered) > 0) {
            any_empty = true;
            empty_mask(r).setTo(255, ~covered);
        }
    }

    if (any_empty && params_.fallback != "black") {
        for (size_t i = 0; i < np; ++i) {
            cv::Mat em;
            if (psize[i] == size) em = empty_mask;
            else cv::resize(empty_mask, em, psize[i], 0, 0, cv::INTER_NEAREST);
            if (params_.fallback == "replicate") {
                cv::Mat rep;
                cv::warpAffine(cur->planes[i], rep, packed_ ? mk : plane_affine(mk, geo[i]), psize[i], interpolation_,
                               cv::BORDER_REPLICATE);
                rep.copyTo(out[i], em);
                continue;
            }
            // extrapolate: each empty pixel takes the colour of the nearest pixel with picture.
            cv::Mat dist, labels;
            cv::distanceTransform(em, dist, labels, cv::DIST_L2, 3, cv::DIST_LABEL_PIXEL);
            std::vector<cv::Point> seeds;  // labels count the zero (picture) pixels in raster order
            seeds.reserve(static_cast<size_t>(em.total()));
            for (int y = 0; y < em.rows; ++y) {
                const uint8_t* row = em.ptr<uint8_t>(y);
                for (int x = 0; x < em.cols; ++x)
                    if (!row[x]) seeds.emplace_back(x, y);
            }
            if (seeds.empty()) continue;
            const size_t es = out[i].elemSize();
            for (int y = 0; y < em.rows; ++y) {
                const uint8_t* row = em.ptr<uint8_t>(y);
                const int* lab = labels.ptr<int>(y);
                for (int x = 0; x < em.cols; ++x) {
                    if (!row[x]) continue;
                    const size_t l = static_cast<size_t>(std::clamp(lab[x], 1, static_cast<int>(seeds.size()))) - 1;
                    std::memcpy(out[i].ptr(y, x), out[i].ptr(seeds[l].y, seeds[l].x), es);
                }
            }
        }
    } else if (any_empty) {
        for (size_t i = 0; i < np; ++i) {
            cv::Mat em;
            if (psize[i] == size) em = empty_mask;
            else cv::resize(empty_mask, em, psize[i], 0, 0, cv::INTER_NEAREST);
            out[i].setTo(geo[i].black, em);
        }
    }
    if (mask_out) *mask_out = mask;
}

}  // namespace aerostab
