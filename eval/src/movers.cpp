#include "aeroeval/movers.hpp"

#include "aeroeval/mover_looks.hpp"
#include "aeroeval/rng.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aeroeval {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A random point well inside the intended view of frame t (10% margin).
cv::Point2d pointInView(const SynthPath& path, int t, Rng& rng, double margin = 0.1) {
    const cv::Size f = path.frame_size;
    const double v = rng.uniform(margin, 1 - margin);  // y first: see rng.hpp (draw order)
    const double u = rng.uniform(margin, 1 - margin);
    const cv::Point2d q(u * (f.width - 1), v * (f.height - 1));
    return apply(path.intended[t].inv(), q);
}

struct MotionPlan {
    int anchor = 0;
    cv::Point2d p;
    double heading = 0;
    double speed = 1;      // output px/frame
    double curvature = 0;  // rad per output px travelled
    bool stops = false;
    int stop_len = 0;
    int ramp = 20;
};

double speedAt(const MotionPlan& m, int t) {
    if (!m.stops) return m.speed;
    if (t < m.anchor) return m.speed * std::clamp(double(m.anchor - t) / m.ramp, 0.0, 1.0);
    if (t <= m.anchor + m.stop_len) return 0.0;
    return m.speed * std::clamp(double(t - m.anchor - m.stop_len) / m.ramp, 0.0, 1.0);
}

void integrate(const MotionPlan& m, int n, double s0, SceneObject& o) {
    o.pos.assign(n, {});
    o.heading.assign(n, 0.0);
    o.speed.assign(n, 0.0);
    for (int t = 0; t < n; ++t) o.speed[t] = speedAt(m, t);
    const int a = std::clamp(m.anchor, 0, n - 1);
    o.pos[a] = m.p;
    o.heading[a] = m.heading;
    const double kw = m.curvature * s0;  // rad per world px
    // Exact arc steps of length ds (world px), midpoint heading.
    auto step = [&](cv::Point2d p, double th, double ds, cv::Point2d& p2, double& th2) {
        const double mid = th + 0.5 * kw * ds;
        p2 = p + ds * cv::Point2d(std::cos(mid), std::sin(mid));
        th2 = th + kw * ds;
    };
    for (int t = a; t + 1 < n; ++t) {
        const double ds = 0.5 * (o.speed[t] + o.speed[t + 1]) / s0;
        step(o.pos[t], o.heading[t], ds, o.pos[t + 1], o.heading[t + 1]);
    }
    for (int t = a; t > 0; --t) {
        const double ds = 0.5 * (o.speed[t] + o.speed[t - 1]) / s0;
        step(o.pos[t], o.heading[t], -ds, o.pos[t - 1], o.heading[t - 1]);
    }
}

double streetHeading(double street, Rng& rng) {
    const int q = int(rng.uniform() * 4.0) % 4;
    return street + q * 90.0 * kDeg + rng.normal(0.0, 3.0) * kDeg;
}

// What the planning steps share; one random stream, drawn in a fixed order.
struct Planner {
    const MoverConfig& cfg;
    const SynthPath& path;
    ObjectScene& sc;
    Rng rng;
    int n = 0;
    double s0 = 1, street = 0;
    int next_id = 1;

    void planMovers(int count, ObjectKind kind);
    void planLarge();
    void planParked();
};

// Moving vehicles or people: some in crossing pairs, some stopping, some curving.
void Planner::planMovers(int count, ObjectKind kind) {
    const bool veh = kind == ObjectKind::Vehicle;
    const int paired = int(std::floor(count * cfg.cross_share / 2.0)) * 2;
    MotionPlan partner;
    for (int i = 0; i < count; ++i) {
        SceneObject o;
        o.id = next_id++;
        o.kind = kind;
        MotionPlan m;
        const bool in_pair = i < paired;
        const bool second = in_pair && (i % 2 == 1);
        m.speed = veh ? rng.uniform(cfg.vehicle_speed_lo, cfg.vehicle_speed_hi)
                      : rng.uniform(cfg.person_speed_lo, cfg.person_speed_hi);
        const double u_stop = rng.uniform(), u_curve = rng.uniform();
        // One draw per declarator (rng.hpp, draw order).
        const double curv_abs = rng.uniform(veh ? 1.0 / 600 : 1.0 / 200, veh ? 1.0 / 150 : 1.0 / 40),
                     curv = curv_abs * (rng.uniform() < 0.5 ? -1.0 : 1.0);
        const double t_lo = rng.uniform(), dt_abs = rng.uniform(8.0, 30.0), dt = dt_abs * (rng.uniform() < 0.5 ? -1 : 1);
        const double turn_side = (rng.uniform() < 0.5 ? 90.0 : -90.0) * kDeg,
                     turn = turn_side + rng.normal(0.0, veh ? 4.0 : 15.0) * kDeg;
        const int stop_len = int(rng.uniform(40.0, 100.0));
        if (second) {
            m.p = partner.p;
            m.anchor = std::clamp(int(std::lround(partner.anchor + dt)), 0, n - 1);
            m.heading = partner.heading + turn;
        } else {
            m.stops = !in_pair && u_stop < cfg.stop_share;
            m.stop_len = stop_len;
            // Stoppers stop in the first half, so that they are seen driving off.
            m.anchor = std::clamp(int(m.stops ? (0.1 + 0.4 * t_lo) * n : (0.2 + 0.6 * t_lo) * n), 0, n - 1);
            m.p = pointInView(path, m.anchor, rng, 0.15);
            m.heading = veh ? streetHeading(street, rng) : rng.uniform(0.0, 360.0) * kDeg;
            if (!in_pair && u_curve < cfg.curve_share) m.curvature = curv;
            partner = m;
        }
        integrate(m, n, s0, o);
        if (veh) {
            carBody(o, cfg.vehicle_len_lo, cfg.vehicle_len_hi, s0, rng);
        } else {
            const double d = rng.uniform(cfg.person_size_lo, cfg.person_size_hi);
            o.width = d / s0;                              // across the walking direction
            o.length = d * rng.uniform(0.6, 0.75) / s0;    // along it
            o.colour = clothesColour(rng);
        }
        sc.objects.push_back(std::move(o));
    }
}

// Large vehicles (lorries, buses) through the middle of the view.
void Planner::planLarge() {
    for (int i = 0; i < cfg.large; ++i) {
        SceneObject o;
        o.id = next_id++;
        o.kind = ObjectKind::Vehicle;
        MotionPlan m;
        m.speed = rng.uniform(cfg.large_speed_lo, cfg.large_speed_hi);
        m.anchor = std::clamp(int(rng.uniform(0.4, 0.6) * n), 0, n - 1);
        m.p = pointInView(path, m.anchor, rng, 0.35);
        m.heading = streetHeading(street, rng);
        integrate(m, n, s0, o);
        const double len = rng.uniform(cfg.large_len_lo, cfg.large_len_hi);
        o.length = len / s0;
        o.width = 0.3 * len / s0;
        o.colour = carPaint(rng);
        sc.objects.push_back(std::move(o));
    }
}

// Parked vehicles, apart from each other.
void Planner::planParked() {
    std::vector<cv::Point2d> placed;
    for (int i = 0; i < cfg.parked; ++i) {
        SceneObject o;
        o.id = next_id++;
        o.kind = ObjectKind::Vehicle;
        o.parked = true;
        carBody(o, cfg.vehicle_len_lo, cfg.vehicle_len_hi, s0, rng);
        cv::Point2d p;
        for (int tries = 0; tries < 50; ++tries) {
            p = pointInView(path, std::clamp(int(rng.uniform() * n), 0, n - 1), rng, 0.08);
            bool clear = true;
            for (const cv::Point2d& q : placed) clear = clear && cv::norm(p - q) > 1.3 * cfg.vehicle_len_hi / s0;
            if (clear) break;
        }
        placed.push_back(p);
        const double h = streetHeading(street, rng);
        o.pos.assign(n, p);
        o.heading.assign(n, h);
        o.speed.assign(n, 0.0);
        sc.objects.push_back(std::move(o));
    }
}

}  // namespace

ObjectScene planObjects(const MoverConfig& cfg, const SynthPath& path, uint64_t seed) {
    if (cfg.vehicles < 0 || cfg.people < 0 || cfg.parked < 0)
        throw std::invalid_argument("movers: object counts must be >= 0");
    if (cfg.large < 0) throw std::invalid_argument("movers: object counts must be >= 0");
    if (cfg.vehicles + cfg.people + cfg.parked + cfg.large > 10000) throw std::invalid_argument("movers: too many objects");
    ObjectScene sc;
    const int n = path.frames();
    sc.frames = n;
    sc.s0 = path.s0;
    if (n == 0) return sc;
    Planner P{cfg, path, sc, Rng(mixSeed(seed, 7001))};
    Rng& rng = P.rng;
    // Streets within 15 degrees of the frame axes, so vehicle boxes stay close to
    // their 15-25 px length (a 45-degree car has a square box).
    const double street = rng.uniform(-15.0, 15.0) * kDeg;
    const double sun = rng.uniform(0.0, 360.0) * kDeg;
    sc.shadow = 0.22 * cv::Point2d(std::cos(sun), std::sin(sun));
    P.n = n;
    P.s0 = path.s0;
    P.street = street;
    P.planMovers(cfg.vehicles, ObjectKind::Vehicle);
    P.planLarge();
    P.planMovers(cfg.people, ObjectKind::Person);
    P.planParked();
    return sc;
}

namespace {

// Colour and coverage of one sample at object-local (u along the heading, v
// across; world px). Returns false outside the object.
bool shadeVehicle(const SceneObject& o, double u, double v, cv::Vec3f& c) {
    const double hl = 0.5 * o.length, hw = 0.5 * o.width, r = 0.22 * o.width;
    const double au = std::abs(u), av = std::abs(v);
    if (au > hl || av > hw) return false;
    if (au > hl - r && av > hw - r) {
        const double du = au - (hl - r), dv = av - (hw - r);
        if (du * du + dv * dv > r * r) return false;
    }
    const double fu = u / hl, fv = av / hw;
    const cv::Vec3f glass(38, 36, 34);
    if (fv > 0.86) {
        c = o.colour * 0.78f;
    } else if (fu > 0.18 && fu < 0.44) {
        c = glass;
    } else if (fu < -0.46 && fu > -0.66) {
        c = glass;
    } else if (fu >= -0.46 && fu <= 0.18 && fv < 0.78) {
        c = o.colour * 1.06f + cv::Vec3f(6, 6, 6);
    } else {
        c = o.colour;
    }
    return true;
}

bool shadePerson(const SceneObject& o, double u, double v, cv::Vec3f& c) {
    const double a = 0.5 * o.length, b = 0.5 * o.width;
    const double e = (u * u) / (a * a) + (v * v) / (b * b);
    if (e > 1.0) return false;
    const double head = 0.42;
    c = (u * u + v * v) < (head * b) * (head * b) ? cv::Vec3f(30, 35, 45) : o.colour;
    return true;
}

bool shade(const SceneObject& o, double u, double v, cv::Vec3f& c) {
    return o.kind == ObjectKind::Vehicle ? shadeVehicle(o, u, v, c) : shadePerson(o, u, v, c);
}

bool insideShape(const SceneObject& o, double u, double v) {
    cv::Vec3f c;
    return shade(o, u, v, c);
}

}  // namespace

ObjectSample sampleObject(const SceneObject& o, cv::Point2d shadow, int k, cv::Point2d w, cv::Vec3f& colour) {
    if (k < 0 || k >= int(o.pos.size())) return ObjectSample::None;
    const double th = o.heading[k], ch = std::cos(th), sh = std::sin(th);
    const cv::Point2d d = w - o.pos[k];
    if (shade(o, ch * d.x + sh * d.y, -sh * d.x + ch * d.y, colour)) return ObjectSample::Body;
    const cv::Point2d ds = d - shadow * o.width;
    return insideShape(o, ch * ds.x + sh * ds.y, -sh * ds.x + ch * ds.y) ? ObjectSample::Shadow : ObjectSample::None;
}

void ObjectLayer::renderWorld(cv::Mat& img, const Mat3& world_to_image, int k) const {
    if (k < 0 || k >= scene_.frames) return;
    const Mat3 image_to_world = world_to_image.inv();
    constexpr int S = 4;  // supersampling per axis
    // Draw order: parked, people, moving vehicles.
    std::vector<const SceneObject*> order;
    for (const auto& o : scene_.objects)
        if (o.parked) order.push_back(&o);
    for (const auto& o : scene_.objects)
        if (!o.parked && o.kind == ObjectKind::Person) order.push_back(&o);
    for (const auto& o : scene_.objects)
        if (!o.parked && o.kind == ObjectKind::Vehicle) order.push_back(&o);
    for (const SceneObject* op : order) {
        const SceneObject& o = *op;
        const cv::Point2d p = o.pos[k];
        const double th = o.heading[k], ch = std::cos(th), sh = std::sin(th);
        const cv::Point2d shadow = scene_.shadow * o.width;
        const double reach = 0.5 * std::hypot(o.length, o.width) + cv::norm(shadow) + 1.0;
        double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
        for (int sx = -1; sx <= 1; sx += 2)
            for (int sy = -1; sy <= 1; sy += 2) {
                const cv::Point2d q = apply(world_to_image, p + cv::Point2d(sx * reach, sy * reach));
                x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
            }
        const int ix0 = std::max(0, int(std::floor(x0)) - 1), ix1 = std::min(img.cols - 1, int(std::ceil(x1)) + 1);
        const int iy0 = std::max(0, int(std::floor(y0)) - 1), iy1 = std::min(img.rows - 1, int(std::ceil(y1)) + 1);
        if (ix0 > ix1 || iy0 > iy1) continue;
        for (int y = iy0; y <= iy1; ++y) {
            cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
            for (int x = ix0; x <= ix1; ++x) {
                int n_body = 0, n_shadow = 0;
                cv::Vec3f sum(0, 0, 0);
                for (int j = 0; j < S; ++j)
                    for (int i = 0; i < S; ++i) {
                        // Pixel centre at integer coordinates: samples in (x-0.5, x+0.5).
                        const cv::Point2d w =
                            apply(image_to_world, cv::Point2d(x - 0.5 + (i + 0.5) / S, y - 0.5 + (j + 0.5) / S));
                        const cv::Point2d d = w - p;
                        const double u = ch * d.x + sh * d.y, v = -sh * d.x + ch * d.y;
                        cv::Vec3f c;
                        if (shade(o, u, v, c)) {
                            sum += c;
                            ++n_body;
                        } else {
                            const cv::Point2d ds = d - shadow;
                            if (insideShape(o, ch * ds.x + sh * ds.y, -sh * ds.x + ch * ds.y)) ++n_shadow;
                        }
                    }
                if (n_body == 0 && n_shadow == 0) continue;
                const float body = float(n_body) / (S * S), shad = float(n_shadow) / (S * S);
                cv::Vec3f& px = row[x];
                const cv::Vec3f bg = px * (1.0f - 0.45f * shad / std::max(1e-6f, 1.0f - body));
                px = n_body ? bg * (1.0f - body) + sum * (1.0f / (S * S)) : bg;
            }
        }
    }
}

std::vector<ObjectBox> objectBoxes(const ObjectScene& scene, const MoverConfig& cfg, const Mat3& H, cv::Size frame,
                                   int k) {
    std::vector<ObjectBox> out;
    if (k < 0 || k >= scene.frames) return out;
    for (const SceneObject& o : scene.objects) {
        const cv::Point2d p = o.pos[k];
        const double th = o.heading[k], ch = std::cos(th), sh = std::sin(th);
        // Outline samples of the footprint (rectangle corners; 16 points of the ellipse).
        std::vector<cv::Point2d> outline;
        const double hl = 0.5 * o.length, hw = 0.5 * o.width;
        if (o.kind == ObjectKind::Vehicle) {
            for (int su = -1; su <= 1; su += 2)
                for (int sv = -1; sv <= 1; sv += 2) outline.emplace_back(su * hl, sv * hw);
        } else {
            for (int i = 0; i < 32; ++i) {
                const double a = 2 * M_PI * i / 32;
                outline.emplace_back(hl * std::cos(a), hw * std::sin(a));
            }
        }
        double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
        for (const cv::Point2d& l : outline) {
            const cv::Point2d w = p + cv::Point2d(ch * l.x - sh * l.y, sh * l.x + ch * l.y);
            const cv::Point2d q = apply(H, w);
            x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
        }
        // Centre convention -> edge convention: +0.5.
        const cv::Rect2d full(x0 + 0.5, y0 + 0.5, x1 - x0, y1 - y0);
        const cv::Rect2d clipped = full & cv::Rect2d(0, 0, frame.width, frame.height);
        if (clipped.width < 1.0 || clipped.height < 1.0) continue;  // slivers of < 1 px are not written
        ObjectBox b;
        b.frame = k;
        b.id = o.id;
        b.kind = o.kind;
        b.parked = o.parked;
        b.box = clipped;
        b.visibility = full.area() > 0 ? clipped.area() / full.area() : 0.0;
        b.speed = o.speed[k];
        b.consider = !o.parked && b.speed >= cfg.moving_min_speed && b.visibility >= cfg.min_visibility;
        out.push_back(b);
    }
    return out;
}

}  // namespace aeroeval
