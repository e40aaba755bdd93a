// detection_fixture.hpp — in-memory shaky aerial clips with moving objects
// of known tracks, and the detection metrics (DR, FAR, track coverage) the
// moving-object tests judge by.
//
// The world is an aerial still; objects are drawn into it in world pixels
// (so parked ones stay put on the ground and moving ones move over it), then
// a shaking, panning camera looks at it: frame = similarity(world), bilinear,
// plus Gaussian sensor noise.
//   vehicles: rotated rectangles 15-25 px long with windscreen and roof,
//             0.5-4 px/frame; people: blobs 4-7 px, 0.3-1.2 px/frame;
//   parked:   vehicles that never move (must never be reported).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/assignment.hpp"
#include "aerostab/similarity.hpp"

namespace fixture {

using aerostab::Similarity;

enum class Kind { Vehicle, Person, Parked, Large };

struct Object {
    Kind kind = Kind::Vehicle;
    cv::Point2d start;     // world px, centre at frame 0
    cv::Point2d velocity;  // world px/frame
    double length = 20, width = 9;
    cv::Scalar color;
    int stop_at = -1;      // frame from which it stands still (-1: never)
    cv::Mat texture;       // Large: drawn as this patch
    cv::Point2d at(int k) const {
        const int kk = stop_at >= 0 ? std::min(k, stop_at) : k;
        return start + velocity * kk;
    }
    bool moving_at(int k) const { return kind != Kind::Parked && (stop_at < 0 || k < stop_at) && cv::norm(velocity) > 0; }
};

struct CameraSpec {
    double shake_px = 2.5;     // RMS per axis
    double rot_deg = 0.15;     // RMS
    double zoom = 0.002;       // RMS relative
    cv::Point2d pan{0.4, 0.1}; // world px per frame
};

struct Clip {
    cv::Size size;
    std::vector<cv::Mat> frames;
    std::vector<Similarity> world_to_frame;  // centred frame coordinates
    std::vector<Similarity> motion;          // frame k-1 -> k, centred (identity for k = 0)
    std::vector<Object> objects;
};

inline cv::Mat world_image(const std::string& samples_dir, int which) {
    if (which == 0) return cv::imread(samples_dir + "/aero1.jpg");
    // A 960x720 part of the Songdo still at half size: real parked traffic on real roads.
    cv::Mat s = cv::imread(samples_dir + "/songdo_00003_1080p.jpg");
    if (s.empty()) return s;
    cv::Mat part = s(cv::Rect(320, 60, 1280, 960)), out;
    cv::resize(part, out, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    return out;
}

// Sum of sinusoids, zero-mean, scaled to `rms`.
inline std::vector<double> shake(int n, double rms, cv::RNG& rng) {
    std::vector<double> v(n, 0.0);
    if (rms <= 0) return v;
    for (int s = 0; s < 4; ++s) {
        const double f = rng.uniform(0.5, 3.0) / 30.0, ph = rng.uniform(0.0, 2 * M_PI), a = rng.uniform(0.5, 1.0);
        for (int k = 0; k < n; ++k) v[k] += a * std::sin(2 * M_PI * f * k + ph);
    }
    double m = 0, q = 0;
    for (double x : v) m += x;
    m /= n;
    for (double& x : v) { x -= m; q += x * x; }
    const double r = std::sqrt(q / n);
    for (double& x : v) x *= rms / std::max(r, 1e-9);
    return v;
}

inline std::vector<cv::Point2d> corners(const Object& o, int k) {
    const cv::Point2d c = o.at(k);
    const double sp = cv::norm(o.velocity);
    const cv::Point2d u = sp > 0 ? o.velocity * (1.0 / sp) : cv::Point2d(1, 0), v(-u.y, u.x);
    const double hl = 0.5 * o.length, hw = 0.5 * o.width;
    return {c + u * hl + v * hw, c + u * hl - v * hw, c - u * hl - v * hw, c - u * hl + v * hw};
}

inline void fill(cv::Mat& img, const std::vector<cv::Point2d>& poly, const cv::Scalar& col) {
    std::vector<cv::Point> p;
    for (const auto& q : poly) p.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{p}, col, cv::LINE_AA, 4);
}

inline void draw(cv::Mat& world, const Object& o, int k) {
    const cv::Point2d c = o.at(k);
    if (o.kind == Kind::Person) {
        cv::ellipse(world, cv::Point(cvRound(c.x * 16), cvRound(c.y * 16)),
                    cv::Size(cvRound(o.length * 8), cvRound(o.width * 8)), 0, 0, 360, o.color, -1, cv::LINE_AA, 4);
        return;
    }
    if (o.kind == Kind::Large) {
        const cv::Matx23d A(1, 0, c.x - 0.5 * (o.texture.cols - 1), 0, 1, c.y - 0.5 * (o.texture.rows - 1));
        cv::warpAffine(o.texture, world, A, world.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
        return;
    }
    const auto b = corners(o, k);
    fill(world, b, o.color);
    // Windscreen (dark band near the front) and a lighter roof.
    auto lerp = [](cv::Point2d a, cv::Point2d b, double t) { return a + (b - a) * t; };
    fill(world, {lerp(b[0], b[3], 0.18), lerp(b[1], b[2], 0.18), lerp(b[1], b[2], 0.32), lerp(b[0], b[3], 0.32)},
         cv::Scalar(25, 25, 30));
    const cv::Scalar roof = o.color * 0.6 + cv::Scalar(90, 90, 90);
    fill(world, {lerp(lerp(b[0], b[3], 0.35), lerp(b[1], b[2], 0.35), 0.15), lerp(lerp(b[0], b[3], 0.35), lerp(b[1], b[2], 0.35), 0.85),
                 lerp(lerp(b[0], b[3], 0.75), lerp(b[1], b[2], 0.75), 0.85), lerp(lerp(b[0], b[3], 0.75), lerp(b[1], b[2], 0.75), 0.15)},
         roof);
}

// Box of an object in frame k (frame pixels, edge convention).
inline cv::Rect2d gt_box(const Clip& c, const Object& o, int k) {
    std::vector<cv::Point2d> pts;
    if (o.kind == Kind::Person) {
        const cv::Point2d p = o.at(k);
        pts = {p + cv::Point2d(-0.5 * o.length, -0.5 * o.width), p + cv::Point2d(0.5 * o.length, -0.5 * o.width),
               p + cv::Point2d(0.5 * o.length, 0.5 * o.width), p + cv::Point2d(-0.5 * o.length, 0.5 * o.width)};
    } else if (o.kind == Kind::Large) {
        const cv::Point2d p = o.at(k);
        const double hx = 0.5 * o.texture.cols, hy = 0.5 * o.texture.rows;
        pts = {p + cv::Point2d(-hx, -hy), p + cv::Point2d(hx, -hy), p + cv::Point2d(hx, hy), p + cv::Point2d(-hx, hy)};
    } else {
        pts = corners(o, k);
    }
    const cv::Point2d fc((c.size.width - 1) * 0.5, (c.size.height - 1) * 0.5);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& p : pts) {
        const cv::Point2d q = c.world_to_frame[k].apply(p) + fc;
        x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
    }
    return {x0 + 0.5, y0 + 0.5, x1 - x0, y1 - y0};
}

inline double visible(const Clip& c, const cv::Rect2d& b) {
    const cv::Rect2d in = b & cv::Rect2d(0, 0, c.size.width, c.size.height);
    return b.area() > 0 ? in.area() / b.area() : 0.0;
}

struct SceneSpec {
    int seed = 1;
    int world = 0;  // 0 aero1, 1 songdo
    cv::Size size{480, 360};
    int frames = 120;
    int vehicles = 4, people = 4, parked = 3;
    CameraSpec camera;
    double noise = 1.5;
    int stopping = 0;  // of the vehicles, this many stop at mid-clip (stop_at = frames / 2) and stay
    bool large_mover = false;
    double large_speed = 1.2;
    cv::Size2d large_size{0.4, 0.3};  // the large mover's size, as fractions of the frame
    double world_contrast = 1.0;      // < 1: a weakly textured world (the large mover keeps its full texture)
    bool large_enters = false;        // the large mover starts outside the view and drives in (along x)
    bool objects = true;  // false: the same clip without any object
};

inline cv::Scalar random_colour(cv::RNG& rng) {
    // Saturated or grey, bright or dark: contrast against typical ground.
    // One draw per declarator, the last channel first: draws in one call's
    // arguments are unsequenced (gcc and clang take them in opposite orders);
    // this is the order gcc gave them when the clips were tuned.
    const auto bgr = [&rng](int b_lo, int b_hi, int g_lo, int g_hi, int r_lo, int r_hi) {
        const int r = rng.uniform(r_lo, r_hi), g = rng.uniform(g_lo, g_hi), b = rng.uniform(b_lo, b_hi);
        return cv::Scalar(b, g, r);
    };
    const int mode = rng.uniform(0, 4);
    if (mode == 0) return bgr(200, 245, 200, 245, 200, 245);
    if (mode == 1) return bgr(20, 50, 20, 50, 20, 50);
    if (mode == 2) return bgr(20, 60, 20, 60, 150, 230);
    return bgr(140, 220, 60, 120, 20, 60);
}

inline Clip make_clip(const cv::Mat& world, const SceneSpec& s) {
    Clip c;
    c.size = s.size;
    cv::RNG rng(static_cast<uint64_t>(s.seed) * 7919u + 17u);
    const int n = s.frames;
    const auto sx = shake(n, s.camera.shake_px, rng), sy = shake(n, s.camera.shake_px, rng);
    const auto sr = shake(n, s.camera.rot_deg * M_PI / 180.0, rng), sz = shake(n, s.camera.zoom, rng);
    const cv::Point2d wc((world.cols - 1) * 0.5, (world.rows - 1) * 0.5);
    const cv::Point2d c0 = wc - s.camera.pan * (0.5 * (n - 1));
    for (int k = 0; k < n; ++k) {
        const cv::Point2d centre = c0 + s.camera.pan * k + cv::Point2d(sx[k], sy[k]);
        const Similarity rot = Similarity::from_params(1.0 + sz[k], sr[k], 0, 0);
        c.world_to_frame.push_back(rot.after(Similarity{1, 0, -centre.x, -centre.y}));
        c.motion.push_back(k ? c.world_to_frame[k].after(c.world_to_frame[k - 1].inverse()) : Similarity());
    }
    // The ground the camera sees at mid-clip, in world px, for placing objects.
    const cv::Point2d mid = c0 + s.camera.pan * (0.5 * (n - 1));
    const double hw = 0.5 * s.size.width, hh = 0.5 * s.size.height;
    auto place = [&](Kind kind, double speed_lo, double speed_hi) {
        Object o;
        o.kind = kind;
        const double ang = rng.uniform(0.0, 2 * M_PI);
        const double sp = kind == Kind::Parked ? 0.0 : rng.uniform(speed_lo, speed_hi);
        o.velocity = cv::Point2d(std::cos(ang), std::sin(ang)) * sp;
        // Through a point well inside the mid-clip view at a random time.
        // y drawn first (see random_colour: the order the clips were tuned with).
        const double ty = rng.uniform(-0.7, 0.7), tx = rng.uniform(-0.7, 0.7);
        const cv::Point2d through(mid.x + tx * hw, mid.y + ty * hh);
        const double t0 = kind == Kind::Parked ? 0.0 : rng.uniform(0.25, 0.75) * n;
        o.start = through - o.velocity * t0;
        if (kind == Kind::Person) {
            o.length = rng.uniform(4.0, 7.0);
            o.width = rng.uniform(4.0, 7.0);
            // Dark on bright ground, bright on dark ground (where it crosses the
            // middle of the view): people the eye can find.
            const cv::Rect around(cvRound(through.x) - 6, cvRound(through.y) - 6, 13, 13);
            cv::Mat g;
            cv::cvtColor(world(around & cv::Rect(0, 0, world.cols, world.rows)), g, cv::COLOR_BGR2GRAY);
            const double lum = cv::mean(g)[0];
            o.color = lum > 120 ? cv::Scalar::all(rng.uniform(20, 60)) : cv::Scalar::all(rng.uniform(200, 245));
        } else {
            o.length = rng.uniform(15.0, 25.0);
            o.width = o.length * rng.uniform(0.42, 0.5);
            o.color = random_colour(rng);
            if (kind == Kind::Parked) o.velocity = cv::Point2d(std::cos(ang), std::sin(ang)) * 1e-9;  // heading only
        }
        c.objects.push_back(o);
    };
    if (s.objects) {
        for (int i = 0; i < s.vehicles; ++i) {
            place(Kind::Vehicle, 0.5, 4.0);
            if (i < s.stopping) c.objects.back().stop_at = n / 2;
        }
        for (int i = 0; i < s.people; ++i) place(Kind::Person, 0.3, 1.2);
        for (int i = 0; i < s.parked; ++i) place(Kind::Parked, 0, 0);
    }
    if (s.large_mover) {
        Object o;
        o.kind = Kind::Large;
        // A textured patch (the world itself, flipped) 40 % of the frame wide.
        cv::Mat patch = world(cv::Rect(40, 40, static_cast<int>(s.large_size.width * s.size.width),
                                       static_cast<int>(s.large_size.height * s.size.height))).clone();
        cv::flip(patch, patch, -1);
        o.texture = patch;
        o.velocity = {s.large_speed, 0.15 * s.large_speed};
        o.start = cv::Point2d(mid.x, mid.y - 0.2 * hh) - o.velocity * (0.5 * n);
        if (s.large_enters) {
            o.velocity = s.camera.pan + cv::Point2d(s.large_speed, 0);
            o.start = cv::Point2d(c0.x - hw - 0.5 * patch.cols - 4, mid.y);
        }
        c.objects.push_back(o);
    }
    cv::Mat ground = world;
    if (s.world_contrast != 1.0) {
        const cv::Scalar mean = cv::mean(world);
        cv::GaussianBlur(world, ground, cv::Size(0, 0), 1.0);
        cv::addWeighted(ground, s.world_contrast, cv::Mat(world.size(), world.type(), mean), 1.0 - s.world_contrast, 0,
                        ground);
    }
    cv::Mat wk;
    for (int k = 0; k < n; ++k) {
        ground.copyTo(wk);
        for (const auto& o : c.objects) draw(wk, o, k);
        cv::Mat frame;
        const Similarity& m = c.world_to_frame[k];
        // Pixel map world -> frame: q = m(p) + fc.
        const cv::Point2d fc((s.size.width - 1) * 0.5, (s.size.height - 1) * 0.5);
        const cv::Matx23d A(m.a, -m.b, m.tx + fc.x, m.b, m.a, m.ty + fc.y);
        cv::warpAffine(wk, frame, A, s.size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        if (s.noise > 0) {
            cv::Mat noise(frame.size(), CV_16SC3);
            cv::RNG nr(static_cast<uint64_t>(s.seed) * 1000003u + k);
            nr.fill(noise, cv::RNG::NORMAL, 0, s.noise);
            cv::Mat f16;
            frame.convertTo(f16, CV_16SC3);
            f16 += noise;
            f16.convertTo(frame, CV_8UC3);
        }
        c.frames.push_back(frame);
    }
    return c;
}

// ---------------------------------------------------------------------------
// Metrics

struct Box {
    int id;
    cv::Rect2d box;
};
using Tracks = std::vector<std::vector<Box>>;  // per frame

struct Metrics {
    int tp = 0, fn = 0, fp = 0;
    int tp_person = 0, fn_person = 0, tp_vehicle = 0, fn_vehicle = 0;
    int tp_slow = 0, fn_slow = 0;  // objects slower than 1.2 px/frame
    int parked_hits = 0;           // frames x reported boxes on a parked vehicle
    int long_objects = 0, covered = 0;  // objects in view >= 60 frames; of them with one track >= 80 %
    double worst_coverage = 1.0;
    // The same for the objects that never touch another mover (centres closer
    // than half their diagonals + 4 px): two people walking into each other
    // are one blob to any detector, and who is who afterwards is a guess.
    int long_isolated = 0, covered_isolated = 0;
    double worst_isolated = 1.0;
    // Objects that do touch other movers, but only movers whose motion is
    // clearly different (velocities apart by >= max(0.5 px/frame, half the
    // faster one's speed)): a constant-velocity prediction tells them apart,
    // so the data allows one track each. Pairs that move alike, or meet
    // slowly (two people walking into each other), are left out.
    int long_crossing = 0, covered_crossing = 0;
    double worst_crossing = 1.0;
    std::vector<std::string> uncovered;  // "object i (kind, speed): coverage, touching" of those below 80 %
    int id_switches = 0;
    double dr() const { return tp + fn ? double(tp) / (tp + fn) : 1.0; }
    double far() const { return tp + fp ? double(fp) / (tp + fp) : 0.0; }
    double dr_person() const { return tp_person + fn_person ? double(tp_person) / (tp_person + fn_person) : 1.0; }
    double dr_vehicle() const { return tp_vehicle + fn_vehicle ? double(tp_vehicle) / (tp_vehicle + fn_vehicle) : 1.0; }
    double dr_slow() const { return tp_slow + fn_slow ? double(tp_slow) / (tp_slow + fn_slow) : 1.0; }
    std::string text() const {
        char b[520];
        std::snprintf(b, sizeof b,
                      "DR %.3f (vehicles %.3f, people %.3f, slow %.3f) FAR %.3f  TP %d FN %d FP %d  parked hits %d  "
                      "coverage >= 80%%: %d/%d objects (worst %.2f), of the isolated %d/%d (worst %.2f), "
                      "of the separable crossing %d/%d (worst %.2f)  id switches %d",
                      dr(), dr_vehicle(), dr_person(), dr_slow(), far(), tp, fn, fp, parked_hits, covered,
                      long_objects, worst_coverage, covered_isolated, long_isolated, worst_isolated, covered_crossing,
                      long_crossing, worst_crossing, id_switches);
        return b;
    }
};

inline double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double in = (a & b).area();
    const double u = a.area() + b.area() - in;
    return u > 0 ? in / u : 0.0;
}

// Per-frame optimal matching at IoU >= min_iou. Targets: moving objects at
// least half in view. Reports on partly visible movers are neither TP nor FP.
inline Metrics evaluate(const Clip& c, const Tracks& tracks, double min_iou = 0.2) {
    Metrics m;
    const int n = static_cast<int>(c.frames.size());
    const int no = static_cast<int>(c.objects.size());
    std::vector<int> in_view(no, 0);
    std::vector<std::map<int, int>> per_track(no);
    std::vector<int> last_id(no, -1);
    for (int k = 0; k < n; ++k) {
        std::vector<int> targets;
        std::vector<cv::Rect2d> tb;
        for (int i = 0; i < no; ++i) {
            const Object& o = c.objects[i];
            const cv::Rect2d b = gt_box(c, o, k);
            if (o.moving_at(k) && visible(c, b) >= 0.5) {
                targets.push_back(i);
                tb.push_back(b);
                ++in_view[i];
            }
        }
        const auto& rep = k < static_cast<int>(tracks.size()) ? tracks[k] : std::vector<Box>{};
        const int nt = static_cast<int>(targets.size()), nr = static_cast<int>(rep.size());
        std::vector<double> cost(static_cast<size_t>(nt) * nr, aerostab::kForbidden);
        for (int i = 0; i < nt; ++i)
            for (int j = 0; j < nr; ++j) {
                const double v = iou(tb[i], rep[j].box);
                if (v >= min_iou) cost[static_cast<size_t>(i) * nr + j] = 1.0 - v;
            }
        const auto match = aerostab::solve_assignment(cost, nt, nr);
        std::vector<char> used(nr, 0);
        for (int i = 0; i < nt; ++i) {
            const Object& o = c.objects[targets[i]];
            const bool person = o.kind == Kind::Person;
            const bool slow = cv::norm(o.velocity) < 1.2;
            if (match[i] >= 0) {
                used[match[i]] = 1;
                ++m.tp;
                (person ? m.tp_person : m.tp_vehicle)++;
                if (slow) ++m.tp_slow;
                const int id = rep[match[i]].id;
                per_track[targets[i]][id]++;
                if (last_id[targets[i]] >= 0 && last_id[targets[i]] != id) ++m.id_switches;
                last_id[targets[i]] = id;
            } else {
                ++m.fn;
                (person ? m.fn_person : m.fn_vehicle)++;
                if (slow) ++m.fn_slow;
            }
        }
        for (int j = 0; j < nr; ++j) {
            if (used[j]) continue;
            bool dont_care = false, parked = false;
            for (int i = 0; i < no; ++i) {
                const Object& o = c.objects[i];
                const cv::Rect2d b = gt_box(c, o, k);
                if (iou(b, rep[j].box) < min_iou) continue;
                if (!o.moving_at(k)) parked = true;
                else dont_care = true;  // a mover less than half in view
            }
            if (parked) ++m.parked_hits;
            if (!dont_care) ++m.fp;
        }
    }
    for (int i = 0; i < no; ++i) {
        if (in_view[i] < 60) continue;
        ++m.long_objects;
        int best = 0;
        for (const auto& [id, cnt] : per_track[i]) best = std::max(best, cnt);
        const double cov = double(best) / in_view[i];
        m.worst_coverage = std::min(m.worst_coverage, cov);
        if (cov >= 0.8) ++m.covered;
        bool touching = false, separable = true;
        for (int j = 0; j < no; ++j) {
            if (j == i || c.objects[j].kind == Kind::Parked) continue;
            bool touch = false;
            for (int k = 0; k < n && !touch; ++k) {
                const cv::Rect2d a = gt_box(c, c.objects[i], k), b = gt_box(c, c.objects[j], k);
                const double d = std::hypot(a.x + 0.5 * a.width - b.x - 0.5 * b.width, a.y + 0.5 * a.height - b.y - 0.5 * b.height);
                touch = d < 0.5 * (std::hypot(a.width, a.height) + std::hypot(b.width, b.height)) + 4.0;
            }
            if (!touch) continue;
            touching = true;
            const cv::Point2d vi = c.objects[i].velocity, vj = c.objects[j].velocity;
            const double apart = cv::norm(vi - vj);
            separable = separable && c.objects[j].stop_at < 0 && c.objects[i].stop_at < 0 &&
                        apart >= std::max(0.5, 0.5 * std::max(cv::norm(vi), cv::norm(vj)));
        }
        if (!touching) {
            ++m.long_isolated;
            m.worst_isolated = std::min(m.worst_isolated, cov);
            if (cov >= 0.8) ++m.covered_isolated;
        } else if (separable) {
            ++m.long_crossing;
            m.worst_crossing = std::min(m.worst_crossing, cov);
            if (cov >= 0.8) ++m.covered_crossing;
        }
        if (cov < 0.8) {
            char b[160];
            std::snprintf(b, sizeof b, "object %d (%s, %.2f px/frame): one track covers %.0f%%%s", i,
                          c.objects[i].kind == Kind::Person ? "person" : "vehicle", cv::norm(c.objects[i].velocity),
                          100.0 * cov, !touching ? "" : separable ? ", crosses a mover moving differently" : ", touches another mover");
            m.uncovered.push_back(b);
        }
    }
    return m;
}

}  // namespace fixture
