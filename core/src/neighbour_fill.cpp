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
constexpr float kWorthAdding = 0.02f;  // a source adds nothing where it would add less weight than this
constexpr float kLeft = 0.01f;         // a pixel with less weight than this left to take is done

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

// Bilinear weight (8-bit map, 0 outside) at (u, v), in 0..1.
inline float weight_at(const cv::Mat& w, double u, double v) {
    const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
    if (x0 < -1 || y0 < -1 || x0 >= w.cols || y0 >= w.rows) return 0.0f;
    const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
    const auto at = [&](int x, int y) -> float {
        return (x < 0 || y < 0 || x >= w.cols || y >= w.rows) ? 0.0f : w.ptr<uint8_t>(y)[x];
    };
    const float top = at(x0, y0) + fx * (at(x0 + 1, y0) - at(x0, y0));
    const float bot = at(x0, y0 + 1) + fx * (at(x0 + 1, y0 + 1) - at(x0, y0 + 1));
    return (top + fy * (bot - top)) * (1.0f / 255.0f);
}

// acc[ch] += c * (img bilinear at (u, v), edges replicated), for an 8- or 16-bit image of `ch` channels.
template <typename T>
inline void add_sample(const cv::Mat& img, double u, double v, float c, float* acc, int ch) {
    const double uc = std::clamp(u, 0.0, img.cols - 1.0), vc = std::clamp(v, 0.0, img.rows - 1.0);
    const int x0 = std::min(static_cast<int>(uc), img.cols - 1), y0 = std::min(static_cast<int>(vc), img.rows - 1);
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const float fx = static_cast<float>(uc - x0), fy = static_cast<float>(vc - y0);
    const T* r0 = img.ptr<T>(y0);
    const T* r1 = img.ptr<T>(y1);
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    for (int k = 0; k < ch; ++k)
        acc[k] += c * (w00 * r0[x0 * ch + k] + w01 * r0[x1 * ch + k] + w10 * r1[x0 * ch + k] + w11 * r1[x1 * ch + k]);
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

NeighbourFill::Cover NeighbourFill::cover(const cv::Matx23d& inv, const cv::Rect& r, const FillFrame& f) const {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const cv::Point2d p : {cv::Point2d(r.x, r.y), cv::Point2d(r.x + r.width - 1, r.y),
                                cv::Point2d(r.x, r.y + r.height - 1), cv::Point2d(r.x + r.width - 1, r.y + r.height - 1)}) {
        const double u = inv(0, 0) * p.x + inv(0, 1) * p.y + inv(0, 2), v = inv(1, 0) * p.x + inv(1, 1) * p.y + inv(1, 2);
        x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
    if (x1 < -1 || y1 < -1 || x0 > width_ || y0 > height_) return Cover::None;
    // The weight is full from `feather` pixels inside the edge (and a pixel more for the interpolation).
    const double f_in = params_.feather;
    if (x0 < f_in || y0 < f_in || x1 > width_ - 1 - f_in || y1 > height_ - 1 - f_in) return Cover::Partial;
    const double grow = params_.object_margin + params_.feather + 1;
    for (const cv::Rect2d& b : f.excluded)
        if (x1 >= b.x - grow && x0 <= b.x + b.width + grow && y1 >= b.y - grow && y0 <= b.y + b.height + grow)
            return Cover::Partial;
    return Cover::Full;
}

void NeighbourFill::fall_back(const cv::Mat& empty, const std::vector<cv::Rect>& rects,
                              const std::vector<PlaneGeometry>& geo, const std::vector<cv::Size>& psize,
                              const std::vector<cv::Mat>& current, const cv::Matx23d& mk,
                              std::vector<cv::Mat>& out) const {
    const cv::Size size(width_, height_);
    for (size_t i = 0; i < out.size(); ++i) {
        cv::Mat em;
        if (psize[i] == size) em = empty;
        else cv::resize(empty, em, psize[i], 0, 0, cv::INTER_NEAREST);
        if (params_.fallback == "black") {
            out[i].setTo(geo[i].black, em);
            continue;
        }
        if (params_.fallback == "replicate") {
            cv::Mat rep;
            cv::warpAffine(current[i], rep, packed_ ? mk : plane_affine(mk, geo[i]), psize[i], interpolation_,
                           cv::BORDER_REPLICATE);
            rep.copyTo(out[i], em);
            continue;
        }
        // extrapolate: each empty pixel takes the colour of the nearest pixel
        // with picture, looked for within a tile around its rectangle.
        const size_t es = out[i].elemSize();
        for (const cv::Rect& lr : rects) {
            const cv::Rect grown = cv::Rect(lr.x - kTile, lr.y - kTile, lr.width + 2 * kTile, lr.height + 2 * kTile) &
                                   cv::Rect(0, 0, width_, height_);
            const cv::Rect r = packed_ ? grown : plane_rect(grown, geo[i], psize[i]);
            const cv::Mat e = em(r);
            cv::Mat dist, labels;
            cv::distanceTransform(e, dist, labels, cv::DIST_L2, 3, cv::DIST_LABEL_PIXEL);
            std::vector<cv::Point> seeds;  // the labels count the zero (picture) pixels in raster order
            for (int y = 0; y < e.rows; ++y) {
                const uint8_t* row = e.ptr<uint8_t>(y);
                for (int x = 0; x < e.cols; ++x)
                    if (!row[x]) seeds.emplace_back(x, y);
            }
            if (seeds.empty()) {  // no picture near: the current frame's edge, replicated
                cv::Mat rep;
                cv::warpAffine(current[i], rep, shifted(packed_ ? mk : plane_affine(mk, geo[i]), r.x, r.y), r.size(),
                               interpolation_, cv::BORDER_REPLICATE);
                rep.copyTo(out[i](r), e);
                continue;
            }
            cv::Mat o = out[i](r);
            for (int y = 0; y < e.rows; ++y) {
                const uint8_t* row = e.ptr<uint8_t>(y);
                const int* lab = labels.ptr<int>(y);
                for (int x = 0; x < e.cols; ++x) {
                    if (!row[x]) continue;
                    const size_t l = static_cast<size_t>(std::clamp(lab[x], 1, static_cast<int>(seeds.size()))) - 1;
                    std::memcpy(o.ptr(y, x), o.ptr(seeds[l].y, seeds[l].x), es);
                }
            }
        }
    }
}

// One output frame in the making: the current frame's warp in `out`, the
// sources nearest first with their maps, the mask, the empty pixels.
struct NeighbourFill::Job {
    const Held* cur = nullptr;
    std::vector<PlaneGeometry> geo;
    std::vector<cv::Size> psize;
    cv::Matx23d mk, inv_k;                   // current frame -> output, and back
    std::vector<const Held*> sources;        // other frames that may fill, nearest in time first
    std::vector<cv::Matx23d> maps, inverse;  // source -> output, and back
    cv::Mat mask, empty_mask;
    std::vector<cv::Rect> empty_rects;
};

// A tile's working state: the weights per luma pixel (the current frame's
// a_cur, what is left to take `trans`, a source's share `c`), the open
// pixels, and per plane the open samples and what they gathered.
struct NeighbourFill::Tile {
    cv::Rect r;
    int tw = 0, th = 0;
    size_t n = 0;
    std::vector<float> trans, c, a_cur;
    std::vector<int> open, still_open;
    std::vector<std::vector<int>> open_p;
    std::vector<std::vector<float>> acc;
    std::vector<cv::Rect> pr;
    std::vector<cv::Matx23d> inv_p;

    // The weight of plane i's sample ps: c over the luma pixels it stands for.
    float plane_weight(const Job& job, size_t i, int ps) const {
        const PlaneGeometry& g = job.geo[i];
        if (pr[i].size() == r.size()) return c[static_cast<size_t>(ps)];
        const int px = ps % pr[i].width, py = ps / pr[i].width;
        float sum = 0;
        int cnt = 0;
        for (int dy = 0; dy < g.sub_y; ++dy)
            for (int dx = 0; dx < g.sub_x; ++dx) {
                const int lx = px * g.sub_x + dx, ly = py * g.sub_y + dy;
                if (lx < tw && ly < th) sum += c[static_cast<size_t>(ly) * tw + lx], ++cnt;
            }
        return cnt ? sum / cnt : 0.0f;
    }
};

NeighbourFill::Job NeighbourFill::start_job(int64_t k, std::vector<cv::Mat>& out) const {
    Job job;
    job.cur = find(k);
    if (!job.cur) throw std::logic_error("frame " + std::to_string(k) + " is not in the fill ring");
    const size_t np = job.cur->planes.size();
    job.geo = planes_;
    if (packed_) {
        job.geo.assign(1, PlaneGeometry{});
        job.geo[0].black = BorderFiller::packed_black(job.cur->planes[0].channels());
    }
    out.resize(np);
    const cv::Size size(width_, height_);
    job.mk = map(k, k);
    cv::invertAffineTransform(job.mk, job.inv_k);
    job.psize.resize(np);
    for (size_t i = 0; i < np; ++i) {
        job.psize[i] = packed_ ? size : plane_size(width_, height_, job.geo[i]);
        if (out[i].size() != job.psize[i] || out[i].type() != job.cur->planes[i].type())
            out[i].create(job.psize[i], job.cur->planes[i].type());
        cv::warpAffine(job.cur->planes[i], out[i], packed_ ? job.mk : plane_affine(job.mk, job.geo[i]), job.psize[i],
                       interpolation_, cv::BORDER_CONSTANT, job.geo[i].black);
    }
    job.mask = cv::Mat(size, CV_8U, cv::Scalar(kMaskCurrent));
    job.empty_mask = cv::Mat(size, CV_8U, cv::Scalar(0));

    // Sources other than the current frame: same shot, measured, within the window, nearest first.
    const FillFrame& fk = frames_[static_cast<size_t>(k)];
    for (const Held& h : ring_) {
        if (h.index == k || std::llabs(h.index - k) > params_.window) continue;
        if (!future_ && h.index > k) continue;
        const FillFrame& fj = frames_[static_cast<size_t>(h.index)];
        if (fj.shot != fk.shot || !fj.usable) continue;
        job.sources.push_back(&h);
    }
    std::sort(job.sources.begin(), job.sources.end(), [k](const Held* a, const Held* b) {
        const int64_t da = std::llabs(a->index - k), db = std::llabs(b->index - k);
        return da != db ? da < db : a->index < b->index;  // ties: the past first
    });
    for (const Held* h : job.sources) {
        job.maps.push_back(map(h->index, k));
        cv::Matx23d inv;
        cv::invertAffineTransform(job.maps.back(), inv);
        job.inverse.push_back(inv);
    }
    return job;
}

// The current frame's weight over tile r and its open pixels (weight below
// full), and each plane's open samples. False when nothing is open.
bool NeighbourFill::open_tile(const Job& job, const std::vector<cv::Mat>& out, Tile& t) const {
    const cv::Rect& r = t.r;
    t.tw = r.width, t.th = r.height;
    t.n = static_cast<size_t>(t.tw) * t.th;
    t.a_cur.resize(t.n);
    t.trans.resize(t.n);
    t.open.clear();
    const cv::Matx23d& iv = job.inv_k;
    for (int y = 0; y < t.th; ++y)
        for (int x = 0; x < t.tw; ++x) {
            const double ox = r.x + x, oy = r.y + y;
            const size_t q = static_cast<size_t>(y) * t.tw + x;
            t.a_cur[q] = weight_at(base_weight_, iv(0, 0) * ox + iv(0, 1) * oy + iv(0, 2),
                                   iv(1, 0) * ox + iv(1, 1) * oy + iv(1, 2));
            t.trans[q] = 1.0f - t.a_cur[q];
            if (t.a_cur[q] < 1.0f) t.open.push_back(static_cast<int>(q));
        }
    if (t.open.empty()) return false;
    const size_t np = out.size();
    t.open_p.resize(np), t.acc.resize(np), t.pr.resize(np), t.inv_p.resize(np);
    for (size_t i = 0; i < np; ++i) {
        const PlaneGeometry& g = job.geo[i];
        t.pr[i] = packed_ ? r : plane_rect(r, g, job.psize[i]);
        const int pw = t.pr[i].width, ch = out[i].channels();
        t.open_p[i].clear();
        if (t.pr[i].size() == r.size()) {
            t.open_p[i] = t.open;
        } else {
            std::vector<char> seen(t.pr[i].area(), 0);
            for (int q : t.open) {
                const int ps = ((q / t.tw) / g.sub_y) * pw + (q % t.tw) / g.sub_x;
                if (!seen[ps]) seen[ps] = 1, t.open_p[i].push_back(ps);
            }
        }
        t.acc[i].assign(t.pr[i].area() * static_cast<size_t>(ch), 0.0f);
    }
    return true;
}

// Adds c to every plane's open samples of `src`, sampled through the map m
// (frame -> output).
void NeighbourFill::add_planes(const Job& job, const std::vector<cv::Mat>& src, const cv::Matx23d& m,
                               const std::vector<cv::Mat>& out, Tile& t) const {
    for (size_t i = 0; i < out.size(); ++i)
        cv::invertAffineTransform(packed_ ? m : plane_affine(m, job.geo[i]), t.inv_p[i]);
    for (size_t i = 0; i < out.size(); ++i) {
        const int ch = out[i].channels(), pw = t.pr[i].width;
        const bool deep = out[i].depth() == CV_16U;
        const cv::Matx23d& iv = t.inv_p[i];
        for (int ps : t.open_p[i]) {
            const float cw = t.plane_weight(job, i, ps);
            if (cw <= 0) continue;
            float* ac = &t.acc[i][static_cast<size_t>(ps) * ch];
            const int px = t.pr[i].x + ps % pw, py = t.pr[i].y + ps / pw;
            const double u = iv(0, 0) * px + iv(0, 1) * py + iv(0, 2);
            const double v = iv(1, 0) * px + iv(1, 1) * py + iv(1, 2);
            if (deep) add_sample<uint16_t>(src[i], u, v, cw, ac, ch);
            else add_sample<uint8_t>(src[i], u, v, cw, ac, ch);
        }
    }
}

// Each source adds c = its weight x what is left of the pixel (nearest
// first, so the nearest frame in time dominates); pixels with next to
// nothing left to take close.
void NeighbourFill::composite_sources(const Job& job, const std::vector<cv::Mat>& out, Tile& t) const {
    t.c.assign(t.n, 0.0f);
    for (size_t s = 0; s < job.sources.size() && !t.open.empty(); ++s) {
        const FillFrame& fs = frames_[static_cast<size_t>(job.sources[s]->index)];
        const Cover how = cover(job.inverse[s], t.r, fs);
        if (how == Cover::None) continue;
        float cmax = 0;
        const cv::Matx23d& iv = job.inverse[s];
        for (int q : t.open) {
            float wgt = 1.0f;
            if (how == Cover::Partial) {
                const double ox = t.r.x + q % t.tw, oy = t.r.y + q / t.tw;
                wgt = weight_at(job.sources[s]->weight, iv(0, 0) * ox + iv(0, 1) * oy + iv(0, 2),
                                iv(1, 0) * ox + iv(1, 1) * oy + iv(1, 2));
            }
            t.c[q] = wgt * t.trans[q];
            cmax = std::max(cmax, t.c[q]);
        }
        const bool adds = cmax >= kWorthAdding;
        if (adds) {
            add_planes(job, job.sources[s]->planes, job.maps[s], out, t);
            t.still_open.clear();
            for (int q : t.open) {
                t.trans[q] -= t.c[q];
                if (t.trans[q] >= kLeft) t.still_open.push_back(q);
            }
        }
        // Closed pixels keep their share of chroma blocks right: c is 0 for them from now on.
        for (int q : t.open) t.c[q] = 0.0f;
        if (adds) t.open.swap(t.still_open);
    }
}

// What the tile gathered, over the weight it came with, into `out`; the mask
// and the empty pixels.
void NeighbourFill::finish_tile(Job& job, std::vector<cv::Mat>& out, Tile& t) const {
    for (size_t q = 0; q < t.n; ++q) t.c[q] = 1.0f - t.trans[q];  // the total weight
    for (size_t i = 0; i < out.size(); ++i) {
        const int ch = out[i].channels(), pw = t.pr[i].width;
        const bool deep = out[i].depth() == CV_16U;
        const float top = deep ? 65535.0f : 255.0f;
        for (int ps : t.open_p[i]) {
            const float w = t.plane_weight(job, i, ps);
            if (w <= kCovered) continue;
            const float* ac = &t.acc[i][static_cast<size_t>(ps) * ch];
            const int px = t.pr[i].x + ps % pw, py = t.pr[i].y + ps / pw;
            for (int k2 = 0; k2 < ch; ++k2) {
                const float v = std::clamp(ac[k2] / w + 0.5f, 0.0f, top);
                if (deep) out[i].ptr<uint16_t>(py)[px * ch + k2] = static_cast<uint16_t>(v);
                else out[i].ptr<uint8_t>(py)[px * ch + k2] = static_cast<uint8_t>(v);
            }
        }
    }
    bool empty_here = false;
    for (int y = 0; y < t.th; ++y) {
        uint8_t* mrow = job.mask.ptr<uint8_t>(t.r.y + y) + t.r.x;
        uint8_t* erow = job.empty_mask.ptr<uint8_t>(t.r.y + y) + t.r.x;
        for (int x = 0; x < t.tw; ++x) {
            const size_t q = static_cast<size_t>(y) * t.tw + x;
            if (t.c[q] <= kCovered) {
                mrow[x] = kMaskEmpty;
                erow[x] = 255;
                empty_here = true;
            } else if (t.a_cur[q] <= 0) {
                mrow[x] = kMaskFilled;
            }
        }
    }
    if (empty_here) job.empty_rects.push_back(t.r);
}

// Tile by tile where the current frame's weight is below full (its edge band
// and beyond); only the "open" pixels are worked on: those with weight still
// to take (and the chroma samples whose block has one).
void NeighbourFill::render(int64_t k, std::vector<cv::Mat>& out, cv::Mat* mask_out) const {
    Job job = start_job(k, out);
    const FillFrame no_objects;
    Tile t;
    for (int ty = 0; ty < height_; ty += kTile)
        for (int tx = 0; tx < width_; tx += kTile) {
            t.r = cv::Rect(tx, ty, std::min(kTile, width_ - tx), std::min(kTile, height_ - ty));
            if (cover(job.inv_k, t.r, no_objects) == Cover::Full) continue;  // the current frame alone, at full weight
            if (!open_tile(job, out, t)) continue;
            // The current frame first, sampled afresh: its warp in `out` has black blended into the
            // edge pixels, which would darken the seam.
            t.c = t.a_cur;
            add_planes(job, job.cur->planes, job.mk, out, t);
            composite_sources(job, out, t);
            finish_tile(job, out, t);
        }
    if (!job.empty_rects.empty())
        fall_back(job.empty_mask, job.empty_rects, job.geo, job.psize, job.cur->planes, job.mk, out);
    if (mask_out) *mask_out = job.mask;
}

}  // namespace aerostab
