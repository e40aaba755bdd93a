#include "aeroeval/world3d.hpp"

#include "aeroeval/mover_looks.hpp"
#include "aeroeval/rng.hpp"
#include "aeroeval/shake_model.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace aeroeval {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr float kInf = std::numeric_limits<float>::infinity();

// Town layout (world units). A street corridor is the roadway (two driving
// lanes at +-kLane, a parking strip at +-kParkOffset) plus a sidewalk each
// side; blocks fill the rest of the grid cell.
constexpr double kPitch = 210.0;      // grid spacing
constexpr double kRoadHalf = 20.0;    // half the roadway
constexpr double kSidewalk = 10.0;
constexpr double kLane = 6.0;
constexpr double kParkOffset = 15.0;
constexpr double kWalkOffset = kRoadHalf + 6.5;  // clear of the street lights at the kerb
constexpr double kBlockEdge = kRoadHalf + kSidewalk;  // from the street centre line to the block
constexpr int kTile = 8;

struct V3 {
    float x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 normalise(V3 a) {
    const float n = std::sqrt(dot(a, a));
    return n > 0 ? (1.0f / n) * a : a;
}

enum class Look : uint8_t { Building, Trunk, Crown, Pole, Lamp };

struct Prim {
    bool ellipsoid = false;
    Look look = Look::Building;
    int owner = 0;                // structure index
    float cx = 0, cy = 0, cz = 0; // ellipsoid centre; box centre (x, y)
    float ca = 1, sa = 0;         // box: local x axis = (ca, sa)
    float hx = 0, hy = 0, z0 = 0, z1 = 0;
    float r = 0, rz = 0;          // ellipsoid radii (horizontal, vertical)
    cv::Vec3f colour;
    cv::Vec3f tint{1, 1, 1};      // roof tint
    float ox = 0, oy = 0;         // roof texture offset into the still
    float floor_h = 10, bay = 8;  // wall pattern
    float seed = 0;
};

// Pyramid level for a footprint of fp texels: log2(max(fp, 1)) by the
// exponent/mantissa split (piecewise linear, continuous: no level jumps that
// would flicker; per sample it is a hot path).
inline float lodOf(float fp) {
    if (!(fp > 1.0f)) return 0.0f;
    uint32_t b;
    std::memcpy(&b, &fp, 4);
    return float(b) * (1.0f / 8388608.0f) - 127.0f;
}

// Integer hash -> [0, 1).
inline float hash3(int x, int y, int z) {
    uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(z) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return float(h & 0xffffffu) / 16777216.0f;
}

float valueNoise(float x, float y, float z) {
    const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const int ix = int(fx), iy = int(fy), iz = int(fz);
    auto s = [](float t) { return t * t * (3 - 2 * t); };
    const float ux = s(x - fx), uy = s(y - fy), uz = s(z - fz);
    float c[2][2][2];
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            for (int d = 0; d < 2; ++d) c[a][b][d] = hash3(ix + a, iy + b, iz + d);
    auto lerp = [](float p, float q, float t) { return p + (q - p) * t; };
    const float x00 = lerp(c[0][0][0], c[1][0][0], ux), x10 = lerp(c[0][1][0], c[1][1][0], ux);
    const float x01 = lerp(c[0][0][1], c[1][0][1], ux), x11 = lerp(c[0][1][1], c[1][1][1], ux);
    return lerp(lerp(x00, x10, uy), lerp(x01, x11, uy), uz);
}

inline int mirror(int i, int n) {
    if (n == 1) return 0;
    const int p = 2 * (n - 1);
    i %= p;
    if (i < 0) i += p;
    return i < n ? i : p - i;
}

// A pyramid of 8-bit BGR levels (cv::pyrDown: level l texel i sits at level-0
// coordinate i * 2^l), looked up trilinearly.
class Pyramid {
public:
    Pyramid() = default;
    Pyramid(const cv::Mat& base, bool mirrored) : mirrored_(mirrored) {
        levels_.push_back(base);
        while (levels_.back().cols > 8 && levels_.back().rows > 8 && levels_.size() < 12) {
            cv::Mat d;
            cv::pyrDown(levels_.back(), d);
            levels_.push_back(d);
        }
    }
    cv::Vec3f lookup(float x, float y, float lod) const {
        lod = std::clamp(lod, 0.0f, float(levels_.size() - 1));
        const int l0 = int(lod);
        const float t = lod - l0;
        const cv::Vec3f a = bilinear(l0, x, y);
        if (t < 1e-3f || l0 + 1 >= int(levels_.size())) return a;
        return a * (1 - t) + bilinear(l0 + 1, x, y) * t;
    }

private:
    cv::Vec3f bilinear(int l, float x, float y) const {
        const cv::Mat& m = levels_[l];
        const float s = 1.0f / float(1 << l);
        x *= s, y *= s;
        const float fx = std::floor(x), fy = std::floor(y);
        const float ax = x - fx, ay = y - fy;
        int x0 = int(fx), y0 = int(fy), x1 = x0 + 1, y1 = y0 + 1;
        if (mirrored_) {
            x0 = mirror(x0, m.cols), x1 = mirror(x1, m.cols), y0 = mirror(y0, m.rows), y1 = mirror(y1, m.rows);
        } else {
            x0 = std::clamp(x0, 0, m.cols - 1), x1 = std::clamp(x1, 0, m.cols - 1);
            y0 = std::clamp(y0, 0, m.rows - 1), y1 = std::clamp(y1, 0, m.rows - 1);
        }
        const cv::Vec3b* r0 = m.ptr<cv::Vec3b>(y0);
        const cv::Vec3b* r1 = m.ptr<cv::Vec3b>(y1);
        cv::Vec3f out;
        for (int c = 0; c < 3; ++c) {
            const float top = r0[x0][c] + (r0[x1][c] - r0[x0][c]) * ax;
            const float bot = r1[x0][c] + (r1[x1][c] - r1[x0][c]) * ax;
            out[c] = top + (bot - top) * ay;
        }
        return out;
    }
    std::vector<cv::Mat> levels_;
    bool mirrored_ = false;
};

Camera3D makeCamera(const cv::Vec3d& c, double yaw, double pitch, double roll, double f, cv::Point2d pp) {
    const cv::Vec3d h(std::cos(yaw), std::sin(yaw), 0), r0(-std::sin(yaw), std::cos(yaw), 0), z(0, 0, 1);
    const cv::Vec3d fwd = std::sin(pitch) * h - std::cos(pitch) * z;
    const cv::Vec3d down0 = -std::cos(pitch) * h - std::sin(pitch) * z;
    const cv::Vec3d right = std::cos(roll) * r0 + std::sin(roll) * down0;
    const cv::Vec3d down = -std::sin(roll) * r0 + std::cos(roll) * down0;
    Camera3D cam;
    cam.centre = c;
    cam.R = cv::Matx33d(right[0], down[0], fwd[0], right[1], down[1], fwd[1], right[2], down[2], fwd[2]);
    cam.f = f;
    cam.pp = pp;
    return cam;
}

// Ground point seen at a pixel (false if the ray does not go down).
bool groundPoint(const Camera3D& cam, cv::Point2d px, cv::Point2d& g) {
    const cv::Vec3d d = cam.ray(px);
    if (d[2] > -1e-6) return false;
    const double t = -cam.centre[2] / d[2];
    g = {cam.centre[0] + t * d[0], cam.centre[1] + t * d[1]};
    return true;
}

// Local ground scale (frame px per world unit, sqrt |det J|) at a pixel.
double localScale(const Camera3D& cam, cv::Point2d px) {
    const Mat3 H = cam.groundHomography();
    cv::Point2d g;
    if (!groundPoint(cam, px, g)) return 1.0;
    const cv::Point2d a = apply(H, g), bx = apply(H, g + cv::Point2d(1, 0)), by = apply(H, g + cv::Point2d(0, 1));
    const cv::Point2d jx = bx - a, jy = by - a;
    return std::sqrt(std::abs(jx.x * jy.y - jx.y * jy.x));
}

}  // namespace

// ---------------------------------------------------------------- presets

bool isScene3DName(const std::string& n) { return n == "forward" || n == "orbit" || n == "low-hover"; }

Scene3DConfig scene3DPreset(const std::string& name) {
    Scene3DConfig c;
    c.movers.vehicles = 9;
    c.movers.people = 6;
    c.movers.parked = 4;
    c.movers.person_size_hi = 8.0;
    if (name == "forward") {
        c.kind = Scene3DKind::Forward;
        c.altitude = 300, c.pitch_deg = 45, c.speed = 1.5;
    } else if (name == "orbit") {
        c.kind = Scene3DKind::Orbit;
        c.altitude = 260, c.orbit_radius = 310, c.orbit_rate_deg = 0.25;
    } else if (name == "low-hover") {
        c.kind = Scene3DKind::LowHover;
        c.altitude = 330, c.pitch_deg = 10, c.sway = 5.0;
        c.pos_shake = 0.3;
    } else {
        throw std::invalid_argument("unknown 3D scene '" + name + "' (forward, orbit, low-hover)");
    }
    return c;
}

// ---------------------------------------------------------------- camera

bool Camera3D::project(const cv::Vec3d& X, cv::Point2d& px) const {
    const cv::Vec3d c = R.t() * (X - centre);
    if (c[2] <= 1e-9) return false;
    px = {f * c[0] / c[2] + pp.x, f * c[1] / c[2] + pp.y};
    return true;
}

cv::Vec3d Camera3D::ray(cv::Point2d px) const {
    const cv::Vec3d d = R * cv::Vec3d((px.x - pp.x) / f, (px.y - pp.y) / f, 1.0);
    return d / cv::norm(d);
}

Mat3 Camera3D::groundHomography() const {
    const cv::Matx33d Rt = R.t();
    const cv::Vec3d t = -(Rt * centre);
    const cv::Matx33d M(Rt(0, 0), Rt(0, 1), t[0], Rt(1, 0), Rt(1, 1), t[1], Rt(2, 0), Rt(2, 1), t[2]);
    const cv::Matx33d K(f, 0, pp.x, 0, f, pp.y, 0, 0, 1);
    return normalised(K * M);
}

// ---------------------------------------------------------------- the world

namespace {

// The town's plan: the street grid (angle, origin; world <-> grid
// coordinates) and the static structure (primitives and their owners).
struct Layout {
    double ga = 0, gc = 1, gs = 0;  // grid angle, cos, sin
    cv::Point2d go;                 // grid origin
    std::vector<Prim> prims;
    std::vector<StructureInfo> structures;

    cv::Point2d toGrid(cv::Point2d w) const {
        const cv::Point2d d = w - go;
        return {gc * d.x + gs * d.y, -gs * d.x + gc * d.y};
    }
    cv::Point2d fromGrid(cv::Point2d g) const { return go + cv::Point2d(gc * g.x - gs * g.y, gs * g.x + gc * g.y); }
    cv::Point2d gridDir(cv::Point2d g) const { return {gc * g.x - gs * g.y, gs * g.x + gc * g.y}; }
};

struct PoseD {
    cv::Vec3d c;
    double yaw, pitch, roll;
};

// The ground any frame sees, world units (plus room for tall objects near the edges).
struct GroundRegion {
    double x0, y0, x1, y1;
};

const cv::Vec3f kWallPaints[] = {{180, 190, 200}, {150, 160, 175}, {120, 135, 160}, {95, 110, 150},
                                 {200, 200, 195}, {140, 140, 140}, {110, 120, 125}, {170, 180, 165}};

void validateConfig(const cv::Mat& still, const Scene3DConfig& cfg) {
    if (still.empty() || still.type() != CV_8UC3) throw std::invalid_argument("world3d: expected a BGR 8-bit still");
    if (cfg.size.width < 16 || cfg.size.height < 16) throw std::invalid_argument("world3d: frame size must be >= 16x16");
    if (cfg.frames < 1) throw std::invalid_argument("world3d: need at least one frame");
    if (!(cfg.fps > 0)) throw std::invalid_argument("world3d: fps must be > 0");
    if (!(cfg.hfov_deg > 10 && cfg.hfov_deg < 150)) throw std::invalid_argument("world3d: field of view out of range");
    if (!(cfg.altitude > 130)) throw std::invalid_argument("world3d: altitude must be above the buildings (> 130)");
    if (!(cfg.pitch_deg >= 0 && cfg.pitch_deg <= 60)) throw std::invalid_argument("world3d: pitch must be 0..60 deg");
    if (cfg.rot_shake_deg < 0 || cfg.roll_shake_deg < 0 || cfg.pos_shake < 0 || cfg.noise_sigma < 0 || cfg.sway < 0)
        throw std::invalid_argument("world3d: shake and noise amplitudes must be >= 0");
    const MoverConfig& mc = cfg.movers;
    if (mc.vehicles < 0 || mc.people < 0 || mc.parked < 0 || mc.large < 0 ||
        mc.vehicles + mc.people + mc.parked + mc.large > 10000)
        throw std::invalid_argument("world3d: object counts must be 0..10000");
}

// The intended path (the layout stream `lay` continues).
std::vector<PoseD> intendedPoses(const Scene3DConfig& cfg, const Layout& W, Rng& lay) {
    const int n = cfg.frames;
    std::vector<PoseD> ip(n);
    const double pitch = cfg.pitch_deg * kDeg;
    // The town centre the camera looks at: an intersection near the still's centre.
    const cv::Point2d centre = W.fromGrid({0.0, 0.0});
    if (cfg.kind == Scene3DKind::Forward) {
        // Along the streets, 8-25 degrees off so that the view is not symmetric.
        // One draw per declarator: see rng.hpp (draw order).
        const double side = lay.uniform() < 0.5 ? -1 : 1, off = lay.uniform(8, 25) * kDeg,
                     back = lay.uniform() < 0.5 ? 0 : M_PI;
        const double yaw = W.ga + side * off + back;
        const cv::Point2d h(std::cos(yaw), std::sin(yaw));
        const double reach = cfg.altitude * std::tan(pitch);  // ground distance to the frame centre's point
        const double my = lay.uniform(-60, 60), mx = lay.uniform(-60, 60);  // y first (rng.hpp)
        const cv::Point2d mid = centre + cv::Point2d(mx, my);
        for (int k = 0; k < n; ++k) {
            const cv::Point2d c = mid - reach * h + (k - 0.5 * (n - 1)) * cfg.speed * h;
            ip[k] = {cv::Vec3d(c.x, c.y, cfg.altitude), yaw, pitch, 0.0};
        }
    } else if (cfg.kind == Scene3DKind::Orbit) {
        const double a0 = lay.uniform(0, 360) * kDeg, dir = lay.uniform() < 0.5 ? -1 : 1;
        const double ty = lay.uniform(-40, 40), tx = lay.uniform(-40, 40);  // y first (rng.hpp)
        const cv::Point2d target = centre + cv::Point2d(tx, ty);
        const double p_orbit = std::atan2(cfg.orbit_radius, cfg.altitude);
        for (int k = 0; k < n; ++k) {
            const double a = a0 + dir * cfg.orbit_rate_deg * kDeg * (k - 0.5 * (n - 1));
            const cv::Point2d c = target + cfg.orbit_radius * cv::Point2d(std::cos(a), std::sin(a));
            ip[k] = {cv::Vec3d(c.x, c.y, cfg.altitude), a + M_PI, p_orbit, 0.0};
        }
    } else {
        const double yaw = lay.uniform(0, 360) * kDeg;
        const cv::Point2d h(std::cos(yaw), std::sin(yaw));
        const double cy = lay.uniform(-50, 50), cx = lay.uniform(-50, 50);  // y first (rng.hpp)
        const cv::Point2d c0 = centre + cv::Point2d(cx, cy) - cfg.altitude * std::tan(pitch) * h;
        // Wind sway: slow (0.04-0.15 Hz) drift, part of the intended path (a
        // stabilizer should not fight it); it is what makes parallax here.
        Rng srng(mixSeed(cfg.seed, 31002));
        ShakeSpec sp;
        sp.rms = cfg.sway, sp.sines = 3, sp.f_lo_hz = 0.04, sp.f_hi_hz = 0.15, sp.ar_share = 0.0;
        const auto sx = makeShake(sp, n, cfg.fps, srng), sy = makeShake(sp, n, cfg.fps, srng);
        sp.rms = cfg.sway * 0.3;
        const auto sz = makeShake(sp, n, cfg.fps, srng);
        for (int k = 0; k < n; ++k) ip[k] = {cv::Vec3d(c0.x + sx[k], c0.y + sy[k], cfg.altitude + sz[k]), yaw, pitch, 0.0};
    }
    return ip;
}

// Shake (its own stream): pan, tilt, roll, x, y, z in a fixed order.
void shakeCameras(const Scene3DConfig& cfg, const std::vector<PoseD>& ip, double f, cv::Point2d pp,
                  std::vector<Camera3D>& intended, std::vector<Camera3D>& truth) {
    const int n = cfg.frames;
    Rng srng(cfg.seed);
    ShakeSpec sp;
    sp.rms = cfg.rot_shake_deg * kDeg;
    const auto jy = makeShake(sp, n, cfg.fps, srng), jp = makeShake(sp, n, cfg.fps, srng);
    sp.rms = cfg.roll_shake_deg * kDeg;
    const auto jr = makeShake(sp, n, cfg.fps, srng);
    sp.rms = cfg.pos_shake;
    const auto jx = makeShake(sp, n, cfg.fps, srng), jyy = makeShake(sp, n, cfg.fps, srng),
               jz = makeShake(sp, n, cfg.fps, srng);
    for (int k = 0; k < n; ++k) {
        const PoseD& q = ip[k];
        intended.push_back(makeCamera(q.c, q.yaw, q.pitch, q.roll, f, pp));
        // Jitter about the camera's own axes (pan about "down", tilt about
        // "right", roll about the optical axis), so that it moves the image
        // the same way at any pitch.
        Camera3D c = makeCamera(q.c + cv::Vec3d(jx[k], jyy[k], jz[k]), q.yaw, q.pitch, q.roll, f, pp);
        cv::Matx33d J;
        cv::Rodrigues(cv::Vec3d(jp[k], jy[k], jr[k]), J);
        c.R = c.R * J;
        truth.push_back(c);
    }
}

GroundRegion viewRegion(const std::vector<Camera3D>& truth, const std::vector<Camera3D>& intended, cv::Size fs) {
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const auto* path : {&truth, &intended})
        for (const Camera3D& cam : *path)
            for (int i = 0; i <= 4; ++i)
                for (int j = 0; j <= 4; ++j) {
                    if (i != 0 && i != 4 && j != 0 && j != 4) continue;
                    const cv::Point2d q(i * (fs.width - 1) / 4.0, j * (fs.height - 1) / 4.0);
                    cv::Point2d g;
                    if (!groundPoint(cam, q, g)) throw std::invalid_argument("world3d: the view reaches the horizon");
                    x0 = std::min(x0, g.x), x1 = std::max(x1, g.x), y0 = std::min(y0, g.y), y1 = std::max(y1, g.y);
                }
    constexpr double kMargin = 64;
    x0 = std::floor(x0 - kMargin), y0 = std::floor(y0 - kMargin), x1 = std::ceil(x1 + kMargin), y1 = std::ceil(y1 + kMargin);
    if (x1 - x0 > 6000 || y1 - y0 > 6000) throw std::invalid_argument("world3d: the view covers too much ground");
    return {x0, y0, x1, y1};
}

// The ground texture: the still (mirrored beyond its edges) with the streets painted on.
cv::Mat groundTexture(const cv::Mat& still, const Layout& W, const GroundRegion& rg) {
    const double x0 = rg.x0, y0 = rg.y0, x1 = rg.x1, y1 = rg.y1;
    const int gw = int(x1 - x0) + 1, gh = int(y1 - y0) + 1;
    cv::Mat g(gh, gw, CV_8UC3);
    const double gx0 = x0, gy0 = y0;
    const Layout& Wc = W;
    cv::parallel_for_(cv::Range(0, gh), [&](const cv::Range& rr) {
        for (int y = rr.start; y < rr.end; ++y) {
            cv::Vec3b* row = g.ptr<cv::Vec3b>(y);
            for (int x = 0; x < gw; ++x) {
                const int sx = mirror(int(gx0) + x, still.cols), sy = mirror(int(gy0) + y, still.rows);
                const cv::Vec3b sv = still.at<cv::Vec3b>(sy, sx);
                const cv::Vec3f base(sv[0], sv[1], sv[2]);
                const float lum = 0.114f * base[0] + 0.587f * base[1] + 0.299f * base[2];
                cv::Vec3f acc(0, 0, 0);
                // 2x2 sub-texels: the painted edges are anti-aliased.
                for (int sj = 0; sj < 2; ++sj)
                    for (int si = 0; si < 2; ++si) {
                        const cv::Point2d wpt(gx0 + x - 0.25 + 0.5 * si, gy0 + y - 0.25 + 0.5 * sj);
                        const cv::Point2d q = Wc.toGrid(wpt);
                        const double du = q.x - kPitch * std::round(q.x / kPitch);
                        const double dv = q.y - kPitch * std::round(q.y / kPitch);
                        const double au = std::abs(du), av = std::abs(dv);
                        cv::Vec3f c = base;
                        if (au < kRoadHalf || av < kRoadHalf) {
                            const float grain = (hash3(int(wpt.x * 2), int(wpt.y * 2), 7) - 0.5f) * 10.0f;
                            const float v = 80.0f + 0.25f * (lum - 110.0f) + grain;
                            c = cv::Vec3f(v + 2, v + 1, v);
                            const bool in_x = au < kRoadHalf && av < kRoadHalf;
                            // Along-street coordinate and the offset across it.
                            const bool on_u = au < kRoadHalf && !in_x ? true : (av < kRoadHalf && !in_x ? false : au < av);
                            const double across = on_u ? au : av, along = on_u ? q.y : q.x;
                            const double a_other = on_u ? av : au;
                            if (!in_x) {
                                if (across < 0.5 && std::fmod(std::abs(along), 14.0) < 7.0) c = cv::Vec3f(205, 210, 210);
                                if (std::abs(across - (kParkOffset - 5.0)) < 0.4) c = cv::Vec3f(190, 195, 195);
                                if (a_other < kBlockEdge && a_other > kRoadHalf + 1 &&
                                    std::fmod(std::abs(on_u ? q.x : q.y) + 100 * kPitch, 4.0) < 2.0 && across < kRoadHalf - 1)
                                    c = cv::Vec3f(215, 220, 220);  // zebra crossing
                            }
                        } else if (au < kBlockEdge || av < kBlockEdge) {
                            const float v = 140.0f + 0.2f * (lum - 110.0f);
                            c = cv::Vec3f(v + 4, v + 4, v);
                            const double along = au < kBlockEdge ? q.y : q.x;
                            if (std::fmod(std::abs(along) + 1000 * kPitch, 6.0) < 0.5) c *= 0.85f;  // paving joints
                        }
                        acc += c;
                    }
                acc *= 0.25f;
                row[x] = cv::Vec3b(cv::saturate_cast<uchar>(acc[0]), cv::saturate_cast<uchar>(acc[1]),
                                   cv::saturate_cast<uchar>(acc[2]));
            }
        }
    });
    return g;
}

// The structure, block by block (each block's own stream: the layout of a
// block does not depend on the region rendered).
class TownBuilder {
public:
    TownBuilder(Layout& W, uint64_t seed, const GroundRegion& rg) : W(W), seed_(seed), rg_(rg) {}
    void build() {
        const GroundRegion& r = rg_;
        const cv::Point2d corners[4] = {W.toGrid({r.x0, r.y0}), W.toGrid({r.x1, r.y0}), W.toGrid({r.x1, r.y1}),
                                        W.toGrid({r.x0, r.y1})};
        double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
        for (const auto& c : corners) u0 = std::min(u0, c.x), u1 = std::max(u1, c.x), v0 = std::min(v0, c.y), v1 = std::max(v1, c.y);
        const int i0 = int(std::floor(u0 / kPitch)) - 1, i1 = int(std::floor(u1 / kPitch)) + 1;
        const int j0 = int(std::floor(v0 / kPitch)) - 1, j1 = int(std::floor(v1 / kPitch)) + 1;
        for (int bi = i0; bi <= i1; ++bi)
            for (int bj = j0; bj <= j1; ++bj) block(bi, bj);
    }

private:
    static constexpr double inner = kPitch - 2 * kBlockEdge;
    Layout& W;
    uint64_t seed_;
    GroundRegion rg_;

    int addStructure(StructureInfo::Kind kind, double height, cv::Point2d c) {
        StructureInfo s;
        s.kind = kind;
        s.id = int(W.structures.size()) + 1;
        s.height = height;
        s.centre = c;
        W.structures.push_back(s);
        return int(W.structures.size()) - 1;
    }
    Prim* boxPrim(int owner, Look look, cv::Point2d c, double hx, double hy, double ang, double z0, double z1,
                  cv::Vec3f colour) {
        Prim p;
        p.look = look;
        p.owner = owner;
        p.cx = float(c.x), p.cy = float(c.y);
        p.ca = float(std::cos(ang)), p.sa = float(std::sin(ang));
        p.hx = float(hx), p.hy = float(hy), p.z0 = float(z0), p.z1 = float(z1);
        p.colour = colour;
        W.prims.push_back(p);
        return &W.prims.back();
    }
    void addTree(Rng& r, cv::Point2d g_centre, double crown) {
        // Height in proportion to the crown (no lollipops), 15-40.
        const double height = std::clamp(crown * r.uniform(2.3, 3.6), 15.0, 40.0);
        const double rz = std::clamp(0.42 * height, crown, 1.5 * crown);
        const double cz = height - rz;
        const cv::Point2d c = W.fromGrid(g_centre);
        const int owner = addStructure(StructureInfo::Tree, height, c);
        const double tw = r.uniform(0.7, 1.1);
        boxPrim(owner, Look::Trunk, c, tw, tw, W.ga, 0, cz, cv::Vec3f(40, 58, 78));
        Prim p;
        p.ellipsoid = true;
        p.look = Look::Crown;
        p.owner = owner;
        p.cx = float(c.x), p.cy = float(c.y), p.cz = float(cz);
        p.r = float(crown), p.rz = float(rz);
        const float g = float(r.uniform(0.8, 1.15));
        // Red, green, then blue drawn (rng.hpp, draw order).
        const float red = float(r.uniform(35, 70)), green = float(r.uniform(95, 125)) * g, blue = float(r.uniform(30, 55));
        p.colour = cv::Vec3f(blue, green, red);
        p.seed = float(r.uniform(0, 100));
        W.prims.push_back(p);

    }

    void block(int bi, int bj) {
        const double x0 = rg_.x0, y0 = rg_.y0, x1 = rg_.x1, y1 = rg_.y1;
        Rng r(mixSeed(mixSeed(seed_, 40000 + uint64_t(bi + 5000)), uint64_t(bj + 5000)));
        const double bu0 = bi * kPitch + kBlockEdge, bv0 = bj * kPitch + kBlockEdge;
        // Skip blocks wholly outside the region.
        const cv::Point2d bc = W.fromGrid({bu0 + 0.5 * inner, bv0 + 0.5 * inner});
        if (bc.x < x0 - kPitch || bc.x > x1 + kPitch || bc.y < y0 - kPitch || bc.y > y1 + kPitch) return;
        std::vector<cv::Rect2d> taken;  // grid-space footprints already used
        const double kind = r.uniform();
        if (kind < 0.25) park(r, bu0, bv0, taken);
        else buildings(r, bu0, bv0, taken);
        streetLights(r, bi, bj, bu0, bv0);
    }

    void park(Rng& r, double bu0, double bv0, std::vector<cv::Rect2d>& taken) {
        // Park: trees scattered.
        const int nt = int(r.uniform(6, 13));
        for (int t = 0; t < nt; ++t) {
            const double crown = r.uniform(6, 11);
            const double v = r.uniform(crown + 2, inner - crown - 2);  // v first (rng.hpp)
            const double u = r.uniform(crown + 2, inner - crown - 2);
            const cv::Point2d q(bu0 + u, bv0 + v);
            bool clear = true;
            for (const auto& tr : taken) clear = clear && !tr.contains(q);
            if (!clear) continue;
            taken.emplace_back(q.x - crown, q.y - crown, 2 * crown, 2 * crown);
            addTree(r, q, crown);
        }
    }

    // Buildings, and street trees in their front gardens.
    void buildings(Rng& r, double bu0, double bv0, std::vector<cv::Rect2d>& taken) {
        // 1, 2 or 4 buildings.
        const double lu = r.uniform();
        const int nu = lu < 0.35 ? 1 : 2, nv = lu < 0.35 ? 1 : (lu < 0.65 ? 1 : 2);
        const double setback = r.uniform(14, 24);
        const double cell_u = (inner - 2 * setback) / nu, cell_v = (inner - 2 * setback) / nv;
        for (int a = 0; a < nu; ++a)
            for (int b = 0; b < nv; ++b) {
                if (nu * nv > 1 && r.uniform() < 0.25) continue;  // an empty lot
                const double gap = r.uniform(5, 9);
                double hu = 0.5 * cell_u - gap, hv = 0.5 * cell_v - gap;
                const cv::Point2d q(bu0 + setback + (a + 0.5) * cell_u, bv0 + setback + (b + 0.5) * cell_v);
                double ang = 0;
                if (r.uniform() < 0.2) {
                    ang = r.uniform(4, 12) * kDeg;
                    if (r.uniform() < 0.5) ang = -ang;
                    const double ca = std::cos(ang), sa = std::abs(std::sin(ang));
                    const double k = std::min(hu / (hu * ca + hv * sa), hv / (hu * sa + hv * ca));
                    hu *= k, hv *= k;
                }
                const double height = 20 + 100 * std::pow(r.uniform(), 1.6);
                const cv::Point2d c = W.fromGrid(q);
                const int owner = addStructure(StructureInfo::Building, height, c);
                // The shade before the paint, the tint's last channel first (rng.hpp, draw order).
                const float shade = float(r.uniform(0.85, 1.1));
                const cv::Vec3f paint = kWallPaints[int(r.uniform() * 8) % 8] * shade;
                Prim* p = boxPrim(owner, Look::Building, c, hu, hv, W.ga + ang, 0, height, paint);
                const float t2 = float(r.uniform(0.8, 1.15)), t1 = float(r.uniform(0.8, 1.1)), t0 = float(r.uniform(0.8, 1.15));
                p->tint = cv::Vec3f(t0, t1, t2);
                p->ox = float(r.uniform(-2000, 2000)), p->oy = float(r.uniform(-2000, 2000));
                p->floor_h = float(r.uniform(8.5, 11.5));
                p->bay = float(r.uniform(6.5, 10));
                p->seed = float(r.uniform());
                taken.emplace_back(q.x - hu - 2, q.y - hv - 2, 2 * hu + 4, 2 * hv + 4);
            }
        // Street trees in the front gardens (between the block edge and the buildings).
        for (int side = 0; side < 4; ++side) {
            if (r.uniform() < 0.45) continue;
            const double spacing = r.uniform(24, 40), crown = r.uniform(5.5, 8.5);
            const double off = std::min(setback * 0.5, crown + 0.5);
            for (double s = r.uniform(10, 20); s < inner - 10; s += spacing) {
                cv::Point2d q;
                if (side == 0) q = {bu0 + off, bv0 + s};
                else if (side == 1) q = {bu0 + inner - off, bv0 + s};
                else if (side == 2) q = {bu0 + s, bv0 + off};
                else q = {bu0 + s, bv0 + inner - off};
                bool clear = true;
                for (const auto& tr : taken)
                    clear = clear && !(cv::Rect2d(tr.x - crown, tr.y - crown, tr.width + 2 * crown, tr.height + 2 * crown).contains(q));
                if (!clear) continue;
                taken.emplace_back(q.x - crown, q.y - crown, 2 * crown, 2 * crown);
                addTree(r, q, crown);
            }
        }
    }

    void streetLights(Rng& r, int bi, int bj, double bu0, double bv0) {
        // Street lights on this block's kerbs.
        for (int side = 0; side < 4; ++side) {
            if (r.uniform() < 0.35) continue;
            const double spacing = r.uniform(55, 80);
            for (double s = r.uniform(8, 30); s < inner + 2 * kSidewalk - 8; s += spacing) {
                const double wdt = r.uniform(1.0, 3.0), height = r.uniform(20, 60);
                const double kerb = kRoadHalf + 0.5 * wdt + 0.2;  // just off the roadway
                const double along = -kSidewalk + s;
                cv::Point2d q, out;  // out: towards the road
                if (side == 0) q = {bi * kPitch + kerb, bv0 + along}, out = {-1, 0};
                else if (side == 1) q = {(bi + 1) * kPitch - kerb, bv0 + along}, out = {1, 0};
                else if (side == 2) q = {bu0 + along, bj * kPitch + kerb}, out = {0, -1};
                else q = {bu0 + along, (bj + 1) * kPitch - kerb}, out = {0, 1};
                const cv::Point2d c = W.fromGrid(q);
                const int owner = addStructure(StructureInfo::Pole, height, c);
                boxPrim(owner, Look::Pole, c, 0.5 * wdt, 0.5 * wdt, W.ga, 0, height, cv::Vec3f(105, 108, 112));
                const cv::Point2d head = W.fromGrid(q + out * 3.5);
                const double hx = out.x != 0 ? 3.5 : 1.0, hy = out.x != 0 ? 1.0 : 3.5;
                boxPrim(owner, Look::Lamp, head, hx, hy, W.ga, height - 1.2, height + 0.2, cv::Vec3f(120, 122, 125));
            }
        }
    }
};

// Movers on the streets (their own stream): vehicles on the lanes, people
// on the sidewalks, parked cars at the kerb.
class StreetMovers {
public:
    StreetMovers(const Layout& W, const MoverConfig& mc, const std::vector<Camera3D>& intended, cv::Size fs,
                 double s0, uint64_t seed, ObjectScene& sc)
        : W(W), mc(mc), intended_(intended), fs(fs), n(int(intended.size())), s0(s0), rng(mixSeed(seed, 7001)),
          sc(sc) {}
    void plan() {
        sc.frames = n;
        sc.s0 = s0;
        const double sun = rng.uniform(0.0, 360.0) * kDeg;
        sc.shadow = 0.22 * cv::Point2d(std::cos(sun), std::sin(sun));
        vehicles();
        large();
        people();
        parked();
    }

private:
    struct Plan {
        int anchor = 0;
        cv::Point2d p;    // grid
        cv::Point2d dir;  // grid, unit, along a street
        double speed = 1;
        bool stops = false;
        int stop_len = 0;
    };
    const Layout& W;
    const MoverConfig& mc;
    const std::vector<Camera3D>& intended_;
    const cv::Size fs;
    const int n;
    const double s0;
    Rng rng;
    ObjectScene& sc;
    int next_id = 1;

    cv::Point2d pointInView(int t) {
        const double v = rng.uniform(0.3, 0.9);  // y first (rng.hpp, draw order)
        const double u = rng.uniform(0.15, 0.85);
        const cv::Point2d q(u * (fs.width - 1), v * (fs.height - 1));
        cv::Point2d g;
        groundPoint(intended_[t], q, g);
        return W.toGrid(g);
    }
    void integrate(const Plan& m, SceneObject& o) const {
        o.pos.assign(n, {});
        o.heading.assign(n, 0.0);
        o.speed.assign(n, 0.0);
        for (int t = 0; t < n; ++t) {
            double v = m.speed;
            if (m.stops) {
                if (t < m.anchor) v = m.speed * std::clamp((m.anchor - t) / 20.0, 0.0, 1.0);
                else if (t <= m.anchor + m.stop_len) v = 0;
                else v = m.speed * std::clamp((t - m.anchor - m.stop_len) / 20.0, 0.0, 1.0);
            }
            o.speed[t] = v;
        }
        const int a = std::clamp(m.anchor, 0, n - 1);
        std::vector<double> s(n, 0.0);
        for (int t = a + 1; t < n; ++t) s[t] = s[t - 1] + 0.5 * (o.speed[t] + o.speed[t - 1]) / s0;
        for (int t = a - 1; t >= 0; --t) s[t] = s[t + 1] - 0.5 * (o.speed[t] + o.speed[t + 1]) / s0;
        const cv::Point2d wd = W.gridDir(m.dir);
        const double hd = std::atan2(wd.y, wd.x);
        for (int t = 0; t < n; ++t) {
            o.pos[t] = W.fromGrid(m.p + s[t] * m.dir);
            o.heading[t] = hd;
        }
    }
    // Snap a grid point to the nearest street; returns the street's direction.
    static cv::Point2d snap(cv::Point2d q, double offset_for_plus, cv::Point2d& dir, Rng& r) {
        const double cu = kPitch * std::round(q.x / kPitch), cv_ = kPitch * std::round(q.y / kPitch);
        const double sgn = r.uniform() < 0.5 ? 1 : -1;
        if (std::abs(q.x - cu) < std::abs(q.y - cv_)) {
            dir = {0, sgn};
            return cv::Point2d(cu - sgn * offset_for_plus, q.y);  // right-hand traffic
        }
        dir = {sgn, 0};
        return cv::Point2d(q.x, cv_ + sgn * offset_for_plus);
    }

    void vehicles() {
        const int paired = int(std::floor(mc.vehicles * mc.cross_share / 2.0)) * 2;
        Plan partner;
        for (int i = 0; i < mc.vehicles; ++i) {
            SceneObject o;
            o.id = next_id++;
            o.kind = ObjectKind::Vehicle;
            // Cars do not drive through each other: a plan that comes closer
            // than half their lengths to an earlier car (its crossing partner
            // excepted) is drawn again, up to 20 times.
            const bool in_pair = i < paired, second = in_pair && i % 2 == 1;
            Plan m;
            for (int attempt = 0; attempt < 20; ++attempt) {
                m = Plan();
                m.speed = rng.uniform(mc.vehicle_speed_lo, mc.vehicle_speed_hi);
                const double u_stop = rng.uniform(), t_lo = rng.uniform();
                const double dt_abs = rng.uniform(8.0, 30.0), dt = dt_abs * (rng.uniform() < 0.5 ? -1 : 1);
                const int stop_len = int(rng.uniform(40.0, 100.0));
                if (second) {
                    // The cross street through the partner's intersection.
                    const double cu = kPitch * std::round(partner.p.x / kPitch), cv_ = kPitch * std::round(partner.p.y / kPitch);
                    const double sgn = rng.uniform() < 0.5 ? 1 : -1;
                    if (partner.dir.x == 0) m.dir = {sgn, 0}, m.p = {cu, cv_ + sgn * kLane};
                    else m.dir = {0, sgn}, m.p = {cu - sgn * kLane, cv_};
                    m.anchor = std::clamp(int(std::lround(partner.anchor + dt)), 0, n - 1);
                } else {
                    m.stops = !in_pair && u_stop < mc.stop_share;
                    m.stop_len = stop_len;
                    m.anchor = std::clamp(int(m.stops ? (0.1 + 0.4 * t_lo) * n : (0.2 + 0.6 * t_lo) * n), 0, n - 1);
                    cv::Point2d q = pointInView(m.anchor);
                    if (in_pair) {
                        // Pairs meet at an intersection.
                        q = {kPitch * std::round(q.x / kPitch), kPitch * std::round(q.y / kPitch) + 0.01};
                    }
                    m.p = snap(q, kLane, m.dir, rng);
                    if (in_pair) {
                        if (m.dir.x == 0) m.p.y = kPitch * std::round(m.p.y / kPitch);
                        else m.p.x = kPitch * std::round(m.p.x / kPitch);
                    }
                }
                integrate(m, o);
                const double len = rng.uniform(mc.vehicle_len_lo, mc.vehicle_len_hi);
                o.length = len / s0;
                o.width = len * rng.uniform(0.40, 0.47) / s0;
                bool clear = true;
                for (size_t j = 0; j < sc.objects.size() && clear; ++j) {
                    if (second && j + 1 == sc.objects.size()) continue;
                    const SceneObject& q = sc.objects[j];
                    const double gap = 0.5 * (o.length + q.length) + 1.0;
                    for (int t = 0; t < n && clear; ++t) clear = cv::norm(o.pos[t] - q.pos[t]) > gap;
                }
                if (clear) break;
            }
            if (!second) partner = m;
            o.colour = carPaint(rng);
            sc.objects.push_back(std::move(o));
        }
    }
    void large() {
        for (int i = 0; i < mc.large; ++i) {
            SceneObject o;
            o.id = next_id++;
            o.kind = ObjectKind::Vehicle;
            Plan m;
            m.speed = rng.uniform(mc.large_speed_lo, mc.large_speed_hi);
            m.anchor = std::clamp(int(rng.uniform(0.4, 0.6) * n), 0, n - 1);
            m.p = snap(pointInView(m.anchor), 0.0, m.dir, rng);  // large ones take the middle of the road
            integrate(m, o);
            const double len = rng.uniform(mc.large_len_lo, mc.large_len_hi);
            o.length = len / s0;
            o.width = std::min(0.3 * len / s0, 2 * kRoadHalf - 6);
            o.colour = carPaint(rng);
            sc.objects.push_back(std::move(o));
        }
    }
    void people() {
        for (int i = 0; i < mc.people; ++i) {
            SceneObject o;
            o.id = next_id++;
            o.kind = ObjectKind::Person;
            Plan m;
            m.speed = rng.uniform(mc.person_speed_lo, mc.person_speed_hi);
            const double u_stop = rng.uniform(), t_lo = rng.uniform();
            m.stops = u_stop < mc.stop_share;
            m.stop_len = int(rng.uniform(40.0, 100.0));
            m.anchor = std::clamp(int(m.stops ? (0.1 + 0.4 * t_lo) * n : (0.2 + 0.6 * t_lo) * n), 0, n - 1);
            // Sidewalks: either side of the street.
            // The side before the point (rng.hpp, draw order).
            const double side = rng.uniform() < 0.5 ? 1 : -1;
            m.p = snap(pointInView(m.anchor), side * kWalkOffset, m.dir, rng);
            integrate(m, o);
            const double d = rng.uniform(mc.person_size_lo, mc.person_size_hi);
            o.width = d / s0;
            o.length = d * rng.uniform(0.6, 0.75) / s0;
            o.colour = clothesColour(rng);
            sc.objects.push_back(std::move(o));
        }
    }
    void parked() {
        std::vector<cv::Point2d> placed;
        for (int i = 0; i < mc.parked; ++i) {
            SceneObject o;
            o.id = next_id++;
            o.kind = ObjectKind::Vehicle;
            o.parked = true;
            carBody(o, mc.vehicle_len_lo, mc.vehicle_len_hi, s0, rng);
            cv::Point2d p, dir;
            for (int tries = 0; tries < 50; ++tries) {
                p = snap(pointInView(std::clamp(int(rng.uniform() * n), 0, n - 1)), kParkOffset, dir, rng);
                // Not on an intersection, not on another parked car.
                const double along = dir.x == 0 ? p.y : p.x;
                bool clear = std::abs(along - kPitch * std::round(along / kPitch)) > kBlockEdge + 0.6 * o.length;
                for (const cv::Point2d& q : placed) clear = clear && cv::norm(p - q) > 1.3 * mc.vehicle_len_hi / s0;
                if (clear) break;
            }
            placed.push_back(p);
            const cv::Point2d wd = W.gridDir(dir);
            o.pos.assign(n, W.fromGrid(p));
            o.heading.assign(n, std::atan2(wd.y, wd.x));
            o.speed.assign(n, 0.0);
            sc.objects.push_back(std::move(o));
        }
    }
};

// Which primitives and movers may be seen in each 8x8-pixel tile of a frame.
struct ScreenTiles {
    int tw = 0, th = 0;
    std::vector<std::vector<int>> prim_tiles, mover_tiles;
    std::vector<cv::Vec4f> prim_rect;    // per primitive: its screen rect
    std::vector<float> prim_near;        // per primitive: its nearest possible distance
    std::vector<cv::Rect2d> mover_rect;  // per mover: unclipped projected footprint (body only), frame px
};

void addRect(std::vector<std::vector<int>>& tiles, int tw, int th, cv::Size fs, double ax0, double ay0, double ax1,
             double ay1, int idx) {
    if (ax1 < -1 || ay1 < -1 || ax0 > fs.width || ay0 > fs.height) return;
    const int tx0 = std::max(0, int(std::floor((ax0 - 1) / kTile))), tx1 = std::min(tw - 1, int(std::floor((ax1 + 1) / kTile)));
    const int ty0 = std::max(0, int(std::floor((ay0 - 1) / kTile))), ty1 = std::min(th - 1, int(std::floor((ay1 + 1) / kTile)));
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) tiles[size_t(ty) * tw + tx].push_back(idx);
}

// Screen-space culling of the primitives.
void cullPrims(const Layout& W, const Camera3D& cam, cv::Size fs, ScreenTiles& s) {
    const int tw = s.tw, th = s.th;
    std::vector<std::vector<int>>& prim_tiles = s.prim_tiles;
    std::vector<cv::Vec4f>& prim_rect = s.prim_rect;
    std::vector<float>& prim_near = s.prim_near;
    prim_rect.resize(W.prims.size());
    prim_near.resize(W.prims.size());
    // Screen-space culling: the projected bounding box of each primitive lists
    // it in the tiles it may cover (conservative: the hull of projected
    // corners contains the projection when all corners are in front).
    // Per primitive: its screen rect (a cheap per-sample reject before the ray
    // test) and its nearest possible distance (tiles test near ones first and
    // stop once the hit so far is nearer).
    // Frustum side planes (inward normals through the camera centre): a
    // primitive wholly outside one is skipped, also when it straddles the
    // camera plane (whose projection would be unbounded).
    cv::Vec3d side_n[4];
    {
        const auto fc = frameCorners(fs);
        const cv::Vec3d mid = cam.ray(frameCentre(fs));
        for (int e = 0; e < 4; ++e) {
            cv::Vec3d nrm = cam.ray(fc[e]).cross(cam.ray(fc[(e + 1) % 4]));
            if (nrm.dot(mid) < 0) nrm = -nrm;
            side_n[e] = nrm;
        }
    }
        for (size_t i = 0; i < W.prims.size(); ++i) {
        const Prim& p = W.prims[i];
        double ax0 = 1e18, ay0 = 1e18, ax1 = -1e18, ay1 = -1e18;
        int behind = 0;  // corners behind the camera
        {
            const double rad = p.ellipsoid ? std::max(p.r, p.rz) : std::hypot(p.hx, p.hy, 0.5 * (p.z1 - p.z0));
            const double cz = p.ellipsoid ? p.cz : 0.5 * (p.z0 + p.z1);
            prim_near[i] = float(std::max(0.0, cv::norm(cv::Vec3d(p.cx, p.cy, cz) - cam.centre) - rad));
        }
        int outside[4] = {0, 0, 0, 0};
        for (int c = 0; c < 8; ++c) {
            cv::Vec3d X;
            if (p.ellipsoid) {
                X = cv::Vec3d(p.cx + (c & 1 ? p.r : -p.r), p.cy + (c & 2 ? p.r : -p.r), p.cz + (c & 4 ? p.rz : -p.rz));
            } else {
                const double lx = c & 1 ? p.hx : -p.hx, ly = c & 2 ? p.hy : -p.hy;
                X = cv::Vec3d(p.cx + p.ca * lx - p.sa * ly, p.cy + p.sa * lx + p.ca * ly, c & 4 ? p.z1 : p.z0);
            }
            for (int e = 0; e < 4; ++e) outside[e] += side_n[e].dot(X - cam.centre) < 0;
            cv::Point2d q;
            if (!cam.project(X, q)) {
                ++behind;
                continue;
            }
            ax0 = std::min(ax0, q.x), ax1 = std::max(ax1, q.x), ay0 = std::min(ay0, q.y), ay1 = std::max(ay1, q.y);
        }
        if (behind == 8 || outside[0] == 8 || outside[1] == 8 || outside[2] == 8 || outside[3] == 8) continue;
        if (behind > 0) ax0 = ay0 = -1e9, ax1 = ay1 = 1e9;  // straddles the camera plane: everywhere
        prim_rect[i] = cv::Vec4f(float(ax0 - 0.5), float(ay0 - 0.5), float(ax1 + 0.5), float(ay1 + 0.5));
        addRect(prim_tiles, tw, th, fs, ax0, ay0, ax1, ay1, int(i));
    }
    for (auto& t : prim_tiles)
        std::sort(t.begin(), t.end(), [&](int a, int b) { return prim_near[a] < prim_near[b]; });
}

// The movers' tiles (with their shadows) and their body footprints, in draw order.
void listMovers(const ObjectScene& scene, const Camera3D& cam, cv::Size fs, int k, ScreenTiles& s) {
    const int tw = s.tw, th = s.th;
    std::vector<std::vector<int>>& mover_tiles = s.mover_tiles;
    const auto& objs = scene.objects;
    std::vector<cv::Rect2d>& mover_rect = s.mover_rect;
    mover_rect.assign(objs.size(), cv::Rect2d());
    // Draw priority: moving vehicles over people over parked ones (as ObjectLayer).
    std::vector<int> order;
    for (int pass = 0; pass < 3; ++pass)
        for (size_t i = 0; i < objs.size(); ++i) {
            const SceneObject& o = objs[i];
            const int cls = o.parked ? 2 : (o.kind == ObjectKind::Person ? 1 : 0);
            if (cls == pass) order.push_back(int(i));
        }
    for (int i : order) {
        const SceneObject& o = objs[i];
        const cv::Point2d p = o.pos[k];
        const double body = 0.5 * std::hypot(o.length, o.width) + 0.5;
        const double reach = body + cv::norm(scene.shadow * o.width) + 0.5;
        for (int pass = 0; pass < 2; ++pass) {
            const double rr = pass == 0 ? reach : body;
            double ax0 = 1e18, ay0 = 1e18, ax1 = -1e18, ay1 = -1e18;
            bool ok = true;
            for (int sx = -1; sx <= 1; sx += 2)
                for (int sy = -1; sy <= 1; sy += 2) {
                    cv::Point2d q;
                    ok = ok && cam.project(cv::Vec3d(p.x + sx * rr, p.y + sy * rr, 0), q);
                    ax0 = std::min(ax0, q.x), ax1 = std::max(ax1, q.x), ay0 = std::min(ay0, q.y), ay1 = std::max(ay1, q.y);
                }
            if (!ok) break;
            if (pass == 0) addRect(mover_tiles, tw, th, fs, ax0, ay0, ax1, ay1, i);
            else mover_rect[i] = cv::Rect2d(ax0, ay0, ax1 - ax0, ay1 - ay0);
        }
    }
}

// The ground truth of a frame from its sample ids (0 = ground, i + 1 = mover i, -(s + 1) = structure s).
void frameTruth(const cv::Mat& ids, const ScreenTiles& tiles, const Camera3D& cam, const ObjectScene& scene,
                const std::vector<StructureInfo>& structures, const Scene3DConfig& cfg, int k, Frame3D& out) {
    const std::vector<cv::Rect2d>& mover_rect = tiles.mover_rect;
    const int sw = ids.cols, sh = ids.rows;
    // Ground truth from the sample ids.
    struct Acc {
        int n = 0, x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
        void add(int x, int y) {
            ++n;
            x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
        cv::Rect2d box() const { return {0.5 * x0, 0.5 * y0, 0.5 * (x1 - x0 + 1), 0.5 * (y1 - y0 + 1)}; }
    };
    const auto& objs = scene.objects;
    std::vector<Acc> mov(objs.size()), st(structures.size());
    for (int y = 0; y < sh; ++y) {
        const int* row = ids.ptr<int>(y);
        for (int x = 0; x < sw; ++x) {
            const int id = row[x];
            if (id > 0) mov[size_t(id - 1)].add(x, y);
            else if (id < 0) st[size_t(-id - 1)].add(x, y);
        }
    }
    const Mat3 H = cam.groundHomography();
    for (size_t i = 0; i < objs.size(); ++i) {
        if (mov[i].n == 0) continue;
        const SceneObject& o = objs[i];
        // The unoccluded footprint, also beyond the frame: every sample of its
        // projected box whose ground point is on the body.
        const cv::Rect2d& r = mover_rect[i];
        int full = 0;
        for (int sy = int(std::floor(2 * r.y)) - 1; sy <= int(std::ceil(2 * (r.y + r.height))) + 1; ++sy)
            for (int sx = int(std::floor(2 * r.x)) - 1; sx <= int(std::ceil(2 * (r.x + r.width))) + 1; ++sx) {
                cv::Point2d g;
                cv::Vec3f c;
                if (groundPoint(cam, cv::Point2d(0.5 * sx - 0.25, 0.5 * sy - 0.25), g) &&
                    sampleObject(o, scene.shadow, k, g, c) == ObjectSample::Body)
                    ++full;
            }
        ObjectBox b;
        b.frame = k;
        b.id = o.id;
        b.kind = o.kind;
        b.parked = o.parked;
        b.box = mov[i].box();
        if (b.box.width < 1.0 || b.box.height < 1.0) continue;
        b.visibility = std::min(1.0, full > 0 ? double(mov[i].n) / full : 1.0);
        // Speed over the ground in frame px (central difference, this camera).
        const int ka = std::max(0, k - 1), kb = std::min(cfg.frames - 1, k + 1);
        b.speed = kb > ka ? cv::norm(apply(H, o.pos[kb]) - apply(H, o.pos[ka])) / (kb - ka) : 0.0;
        b.consider = !o.parked && b.speed >= cfg.movers.moving_min_speed && b.visibility >= cfg.movers.min_visibility;
        out.objects.push_back(b);
    }
    for (size_t i = 0; i < st.size(); ++i) {
        if (st[i].n < 4) continue;
        StructureBox b;
        b.id = structures[i].id;
        b.cls = structures[i].kind == StructureInfo::Building ? kClassBuilding
                : structures[i].kind == StructureInfo::Tree   ? kClassTree
                                                                : kClassPole;
        b.box = st[i].box();
        b.samples = st[i].n;
        out.structures.push_back(b);
    }
}

}  // namespace

struct World3D::Impl : Layout {
    cv::Vec3f sun_dir;              // towards the sun (float, world)
    Pyramid ground, roof;
    cv::Point2d ground_origin;      // world position of ground texel (0, 0)

    bool intersect(const Prim& p, V3 o, V3 d, float tmax, float& t, int& face) const;
    cv::Vec3f shade(const Prim& p, V3 o, V3 d, float t, int face, float px_angle) const;
    // Ray casting, 2x2 samples per pixel: the frame (float BGR) and the id of each sample.
    void castRays(const ScreenTiles& tiles, const Camera3D& cam, cv::Size fs, const ObjectScene& scene, int k,
                  cv::Mat& frame, cv::Mat& ids) const;
};

// Ray against a primitive; `face` (boxes): 0/1 = -x/+x, 2/3 = -y/+y (local),
// 4/5 = bottom/top; 6 = ellipsoid.
bool World3D::Impl::intersect(const Prim& p, V3 o, V3 d, float tmax, float& t, int& face) const {
    if (p.ellipsoid) {
        const float k = p.r / p.rz;
        const V3 oc{o.x - p.cx, o.y - p.cy, (o.z - p.cz) * k};
        const V3 dd{d.x, d.y, d.z * k};
        const float a = dot(dd, dd), b = 2 * dot(oc, dd), c = dot(oc, oc) - p.r * p.r;
        const float disc = b * b - 4 * a * c;
        if (disc < 0) return false;
        const float tt = (-b - std::sqrt(disc)) / (2 * a);
        if (tt <= 0 || tt >= tmax) return false;
        t = tt;
        face = 6;
        return true;
    }
    const float lx = o.x - p.cx, ly = o.y - p.cy;
    const float oo[3] = {p.ca * lx + p.sa * ly, -p.sa * lx + p.ca * ly, o.z};
    const float dv[3] = {p.ca * d.x + p.sa * d.y, -p.sa * d.x + p.ca * d.y, d.z};
    const float lo[3] = {-p.hx, -p.hy, p.z0}, hi[3] = {p.hx, p.hy, p.z1};
    float t0 = 0, t1 = tmax;
    int f = -1;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(dv[a]) < 1e-12f) {
            if (oo[a] < lo[a] || oo[a] > hi[a]) return false;
            continue;
        }
        const float inv = 1.0f / dv[a];
        float ta = (lo[a] - oo[a]) * inv, tb = (hi[a] - oo[a]) * inv;
        const int entry = dv[a] > 0 ? 2 * a : 2 * a + 1;
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) t0 = ta, f = entry;
        if (tb < t1) t1 = tb;
        if (t0 > t1) return false;
    }
    if (f < 0) return false;  // origin inside the box
    t = t0;
    face = f;
    return true;
}

// Colour of a primitive hit. `fp_per_t`: the sample spacing in radians (the
// footprint of a sample at distance t is about t * fp_per_t / cos).
cv::Vec3f World3D::Impl::shade(const Prim& p, V3 o, V3 d, float t, int face, float fp_per_t) const {
    const V3 x = o + t * d;
    const V3 sun{sun_dir[0], sun_dir[1], sun_dir[2]};
    if (p.ellipsoid) {
        const float k = p.r / p.rz;
        const V3 n = normalise(V3{x.x - p.cx, x.y - p.cy, (x.z - p.cz) * k * k});
        const float cosang = std::max(0.1f, std::abs(dot(n, d)));
        const float fp = t * fp_per_t / std::sqrt(cosang);
        // Two octaves of leaf clumps; the fine one fades out when a sample covers it.
        const float n1 = valueNoise(0.35f * x.x + p.seed, 0.35f * x.y, 0.35f * x.z);
        const float w2 = std::clamp(1.5f - fp / 1.5f, 0.0f, 1.0f);
        const float n2 = w2 > 0 ? valueNoise(1.1f * x.x, 1.1f * x.y + p.seed, 1.1f * x.z) : 0.5f;
        const float leaf = 0.55f + 0.5f * n1 + 0.35f * w2 * (n2 - 0.5f);
        const float lit = 0.45f + 0.6f * std::max(0.0f, dot(n, sun));
        return p.colour * (leaf * lit);
    }
    // Box faces.
    V3 n;
    float lx = 0, ly = 0;
    {
        const float qx = x.x - p.cx, qy = x.y - p.cy;
        lx = p.ca * qx + p.sa * qy;
        ly = -p.sa * qx + p.ca * qy;
    }
    switch (face) {
        case 0: n = {-p.ca, -p.sa, 0}; break;
        case 1: n = {p.ca, p.sa, 0}; break;
        case 2: n = {p.sa, -p.ca, 0}; break;
        case 3: n = {-p.sa, p.ca, 0}; break;
        case 4: n = {0, 0, -1}; break;
        default: n = {0, 0, 1}; break;
    }
    const float cosang = std::max(0.05f, std::abs(dot(n, d)));
    const float fp = t * fp_per_t / std::sqrt(cosang);
    const float lit = 0.5f + 0.55f * std::max(0.0f, dot(n, sun));
    if (p.look != Look::Building) {
        cv::Vec3f c = p.colour * lit;
        if (p.look == Look::Lamp && face == 4) c = cv::Vec3f(235, 245, 250);
        return c;
    }
    if (face == 5) {
        // Roof: the still elsewhere, tinted and flattened; a parapet along the edge.
        const float edge = std::min(p.hx - std::abs(lx), p.hy - std::abs(ly));
        const float lod = lodOf(fp);
        cv::Vec3f tex = roof.lookup(x.x + p.ox, x.y + p.oy, lod);
        const float grey = 0.333f * (tex[0] + tex[1] + tex[2]);
        cv::Vec3f c;
        for (int i = 0; i < 3; ++i) c[i] = (0.45f * tex[i] + 0.55f * grey) * p.tint[i];
        const float par = std::clamp((2.2f - edge) / std::max(fp, 0.5f) + 0.5f, 0.0f, 1.0f);
        const cv::Vec3f parapet = p.colour * 0.9f;
        return c * (1 - par) + parapet * par;
    }
    // Walls: floors of windows; the pattern fades to its mean when a sample
    // covers a bay (no moire in the far field).
    const float s = (face < 2 ? ly + p.hy : lx + p.hx);
    const float z = x.z;
    const cv::Vec3f wall = p.colour * lit;
    const cv::Vec3f glass_mean = cv::Vec3f(75, 62, 52) * (0.6f + 0.4f * lit);
    const float fade = std::clamp((fp - 0.4f * p.bay) / (0.4f * p.bay), 0.0f, 1.0f);
    const cv::Vec3f mean = wall * 0.72f + glass_mean * 0.28f;
    if (fade >= 1.0f) return mean;
    cv::Vec3f c = wall;
    const float fz = z - p.floor_h * std::floor(z / p.floor_h);
    const float fs = s - p.bay * std::floor(s / p.bay);
    const int floor_i = int(std::floor(z / p.floor_h)), bay_i = int(std::floor(s / p.bay));
    if (z > 0.5f * p.floor_h && z < p.z1 - 2.0f && fz > 0.3f * p.floor_h && fz < 0.8f * p.floor_h &&
        fs > 0.22f * p.bay && fs < 0.78f * p.bay) {
        const float lum = 0.55f + 0.9f * hash3(floor_i, bay_i, int(p.seed * 1000) + face);
        c = cv::Vec3f(75, 62, 52) * (lum * (0.6f + 0.4f * lit));
    } else if (z > p.z1 - 1.2f) {
        c = wall * 1.15f;  // cornice
    }
    return c * (1 - fade) + mean * fade;
}

World3D::~World3D() = default;

const std::vector<StructureInfo>& World3D::structures() const { return impl_->structures; }

std::vector<Mat3> World3D::groundPath(bool intended) const {
    std::vector<Mat3> out;
    for (const Camera3D& c : intended ? intended_ : truth_) out.push_back(c.groundHomography());
    return out;
}

World3D::World3D(const cv::Mat& still, const Scene3DConfig& cfg) : cfg_(cfg), impl_(std::make_unique<Impl>()) {
    validateConfig(still, cfg);
    Impl& W = *impl_;
    const cv::Size fs = cfg.size;
    const double f = 0.5 * fs.width / std::tan(0.5 * cfg.hfov_deg * kDeg);
    const cv::Point2d pp = frameCentre(fs);

    // ---- layout randomness (one stream), shake (another), movers (a third).
    Rng lay(mixSeed(cfg.seed, 31001));
    W.ga = lay.uniform(-15.0, 15.0) * kDeg;
    W.gc = std::cos(W.ga), W.gs = std::sin(W.ga);
    const cv::Point2d still_c((still.cols - 1) * 0.5, (still.rows - 1) * 0.5);
    const double go_y = lay.uniform(0, kPitch), go_x = lay.uniform(0, kPitch);  // y first (rng.hpp)
    W.go = still_c + cv::Point2d(go_x, go_y);
    const double sun_az = lay.uniform(0, 360) * kDeg, sun_el = lay.uniform(35, 60) * kDeg;
    W.sun_dir = cv::Vec3f(float(std::cos(sun_el) * std::cos(sun_az)), float(std::cos(sun_el) * std::sin(sun_az)),
                          float(std::sin(sun_el)));
    shakeCameras(cfg, intendedPoses(cfg, W, lay), f, pp, intended_, truth_);
    s0_ = localScale(intended_[0], pp);

    const GroundRegion region = viewRegion(truth_, intended_, fs);
    W.ground_origin = {region.x0, region.y0};
    W.ground = Pyramid(groundTexture(still, W, region), false);
    W.roof = Pyramid(still.clone(), true);
    TownBuilder(W, cfg.seed, region).build();
    StreetMovers(W, cfg.movers, intended_, fs, s0_, cfg.seed, objects_).plan();
}

Hit World3D::cast(const cv::Vec3d& origin, const cv::Vec3d& dir) const {
    const Impl& W = *impl_;
    const V3 o{float(origin[0]), float(origin[1]), float(origin[2])};
    const V3 d{float(dir[0]), float(dir[1]), float(dir[2])};
    Hit h;
    float best = kInf;
    if (dir[2] < -1e-9) {
        best = float(-origin[2] / dir[2]);
        h.kind = Hit::Ground;
    }
    for (size_t i = 0; i < W.prims.size(); ++i) {
        float t;
        int face;
        if (W.intersect(W.prims[i], o, d, best, t, face)) {
            best = t;
            h.kind = Hit::Structure;
            h.structure = W.prims[i].owner;
            h.roof = W.prims[i].look == Look::Building && face == 5;
        }
    }
    if (h.kind == Hit::None) return h;
    h.t = best;
    h.point = origin + double(best) * dir;
    if (h.kind == Hit::Ground) h.point[2] = 0;
    return h;
}

void World3D::Impl::castRays(const ScreenTiles& tiles, const Camera3D& cam, cv::Size fs, const ObjectScene& scene,
                             int k, cv::Mat& frame, cv::Mat& ids) const {
    const int tw = tiles.tw;
    const std::vector<std::vector<int>>& prim_tiles = tiles.prim_tiles;
    const std::vector<std::vector<int>>& mover_tiles = tiles.mover_tiles;
    const std::vector<cv::Vec4f>& prim_rect = tiles.prim_rect;
    const std::vector<float>& prim_near = tiles.prim_near;
    const auto& objs = scene.objects;
    // Ray casting, 2x2 samples per pixel. ids: per sample, 0 = ground,
    // i + 1 = mover i's body, -(s + 1) = structure s.
    const int sw = 2 * fs.width, sh = 2 * fs.height;
    ids.create(sh, sw, CV_32S);
    frame.create(fs, CV_32FC3);
    const cv::Matx33f R(cam.R);
    const V3 org{float(cam.centre[0]), float(cam.centre[1]), float(cam.centre[2])};
    const float inv_f = float(1.0 / cam.f), ppx = float(cam.pp.x), ppy = float(cam.pp.y);
    const float fp_per_t = 0.5f * inv_f;  // sample spacing, radians
    const cv::Vec3f sky(215, 200, 185), haze(200, 195, 190);
    cv::parallel_for_(cv::Range(0, fs.height), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            cv::Vec3f* out = frame.ptr<cv::Vec3f>(y);
            int* id0 = ids.ptr<int>(2 * y);
            int* id1 = ids.ptr<int>(2 * y + 1);
            const int ty = y / kTile;
            for (int x = 0; x < fs.width; ++x) {
                const std::vector<int>& plist = prim_tiles[size_t(ty) * tw + x / kTile];
                const std::vector<int>& mlist = mover_tiles[size_t(ty) * tw + x / kTile];
                cv::Vec3f acc(0, 0, 0);
                for (int s = 0; s < 4; ++s) {
                    const float u = x - 0.25f + 0.5f * (s & 1), v = y - 0.25f + 0.5f * (s >> 1);
                    const cv::Vec3f dc((u - ppx) * inv_f, (v - ppy) * inv_f, 1.0f);
                    const cv::Vec3f dw = R * dc;
                    const V3 d = normalise(V3{dw[0], dw[1], dw[2]});
                    float best = d.z < -1e-6f ? -org.z / d.z : kInf;
                    int hit = -1, face = -1;
                    for (int pi : plist) {
                        if (prim_near[pi] >= best) break;
                        const cv::Vec4f& pr = prim_rect[pi];
                        if (u < pr[0] || u > pr[2] || v < pr[1] || v > pr[3]) continue;
                        float t;
                        int fc;
                        if (intersect(prims[pi], org, d, best, t, fc)) best = t, hit = pi, face = fc;
                    }
                    cv::Vec3f c;
                    int id = 0;
                    if (hit >= 0) {
                        c = shade(prims[hit], org, d, best, face, fp_per_t);
                        id = -(prims[hit].owner + 1);
                    } else if (best < kInf) {
                        const float gx = org.x + best * d.x, gy = org.y + best * d.y;
                        const float fp = best * fp_per_t / std::sqrt(std::max(0.05f, -d.z));
                        c = ground.lookup(gx - float(ground_origin.x), gy - float(ground_origin.y),
                                            lodOf(fp));
                        bool shadowed = false;
                        for (int mi : mlist) {
                            cv::Vec3f mc;
                            const ObjectSample r = sampleObject(objs[mi], scene.shadow, k, cv::Point2d(gx, gy), mc);
                            if (r == ObjectSample::Body) {
                                c = mc;
                                id = mi + 1;
                                break;
                            }
                            shadowed = shadowed || r == ObjectSample::Shadow;
                        }
                        if (id == 0 && shadowed) c *= 0.55f;
                    } else {
                        c = sky;
                    }
                    if (best < kInf) {
                        const float hz = best / (best + 6000.0f);  // haze, ~1 - exp(-t / 6000)
                        c = c * (1 - hz) + haze * hz;
                    }
                    acc += c;
                    (s < 2 ? id0 : id1)[2 * x + (s & 1)] = id;
                }
                out[x] = acc * 0.25f;
            }
        }
    });
}

Frame3D World3D::render(int k, bool with_noise, bool intended) const {
    if (k < 0 || k >= cfg_.frames) throw std::out_of_range("world3d: frame index");
    const Impl& W = *impl_;
    const Camera3D& cam = camera(k, intended);
    const cv::Size fs = cfg_.size;
    ScreenTiles tiles;
    tiles.tw = (fs.width + kTile - 1) / kTile, tiles.th = (fs.height + kTile - 1) / kTile;
    tiles.prim_tiles.resize(size_t(tiles.tw) * tiles.th);
    tiles.mover_tiles.resize(size_t(tiles.tw) * tiles.th);
    cullPrims(W, cam, fs, tiles);
    listMovers(objects_, cam, fs, k, tiles);
    cv::Mat frame, ids;
    W.castRays(tiles, cam, fs, objects_, k, frame, ids);
    if (with_noise && cfg_.noise_sigma > 0) {
        cv::Mat noise(frame.size(), frame.type());
        cv::RNG rng(mixSeed(cfg_.seed, 1000 + uint64_t(k)));
        rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(cfg_.noise_sigma));
        frame += noise;
    }
    Frame3D out;
    frame.convertTo(out.bgr, CV_8UC3);
    frameTruth(ids, tiles, cam, objects_, W.structures, cfg_, k, out);
    return out;
}

}  // namespace aeroeval
