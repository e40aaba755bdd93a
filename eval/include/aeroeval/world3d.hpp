// world3d.hpp — synthetic aerial clips with depth: a 2.5D town under a real
// pinhole camera (the planar synth.hpp world has no parallax).
//
// World: x, y = pixels of the still (x right, y down, as in camera.hpp), z =
// height above the ground in the same units. The ground z = 0 is the still,
// mirrored beyond its edges, with a street grid painted over it (asphalt,
// lane and crossing marks, sidewalks). Streets run in two perpendicular
// directions (the grid angle is within 15 degrees of the still's axes); the
// blocks between them hold the static structure:
//   buildings  boxes aligned with the grid (a few turned a little), 20-120
//              high, roofs = the still at another offset, tinted, with a
//              parapet; walls shaded per face with floors of windows;
//   trees      an ellipsoid crown on a thin trunk, 15-40 high, procedural
//              noisy green, in front gardens and in parks;
//   poles      street lights at the curbs: 1-3 wide, 20-60 high, a lamp head.
// Nothing stands on the roadway, and on the sidewalks only the street lights,
// at the kerb (tree crowns and lamp heads may hang over both): vehicles drive
// on the lanes, parked ones stand at the kerb, people walk mid-sidewalk.
//
// Camera: pinhole, square pixels, focal length from the horizontal field of
// view, principal point at the frame centre ((W-1)/2, (H-1)/2; pixel centres
// at integer coordinates). Orientation: yaw = the ground direction the top of
// the frame looks towards, pitch = angle of the optical axis from nadir,
// roll about the optical axis. The intended path is smooth (per scene); the
// true path adds shake_model.hpp series to position and, as small rotations
// about the camera's own axes, pan, tilt and roll.
//
// Rendering: one ray per sample (2x2 per pixel, box filter), nearest hit
// among the ground plane and the primitives, which are culled against the
// view frustum and in screen space (each primitive's projected bounding box
// lists it in 8x8-pixel tiles, nearest first).
// Ground and roof texture: trilinear lookups in a pyramid (level from the
// ray's footprint), so the far field does not alias. Moving objects are
// shaded on ground hits only (movers.hpp's shapes), so buildings and trees
// occlude them exactly. No cast shadows of the structure.
//
// The ground-plane homography (world z = 0 -> frame) of each camera is exact
// for the ground and for nothing above it.
#pragma once

#include "aeroeval/camera.hpp"
#include "aeroeval/movers.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace aeroeval {

enum class Scene3DKind { Forward, Orbit, LowHover };

struct Scene3DConfig {
    Scene3DKind kind = Scene3DKind::Forward;
    cv::Size size{640, 480};
    int frames = 200;
    double fps = 30.0;
    uint64_t seed = 1;
    double hfov_deg = 65.0;
    // Intended path. Heights and distances in world units (still px).
    double altitude = 354.0;
    double pitch_deg = 45.0;      // optical axis from nadir
    double speed = 1.5;           // forward: world units per frame
    double orbit_radius = 370.0;  // orbit: horizontal distance to the centre
    double orbit_rate_deg = 0.25; // orbit: degrees per frame
    double sway = 0.0;            // low-hover: RMS of the slow position drift per axis, world units
    // Shake (RMS over the clip) added to the intended camera.
    double rot_shake_deg = 0.27;  // pitch and yaw each
    double roll_shake_deg = 0.1;
    double pos_shake = 0.4;       // world units per axis
    double noise_sigma = 1.5;
    MoverConfig movers;
};

// Presets "forward", "orbit", "low-hover" (movers included). Throws
// std::invalid_argument for another name.
Scene3DConfig scene3DPreset(const std::string& name);
bool isScene3DName(const std::string& name);

struct Camera3D {
    cv::Vec3d centre;  // world position
    cv::Matx33d R;     // columns: the camera's right, down and forward axes in world coordinates
    double f = 500.0;  // focal length, px
    cv::Point2d pp;    // principal point
    // Frame pixel of world point X; false if X is not in front of the camera.
    bool project(const cv::Vec3d& X, cv::Point2d& px) const;
    cv::Vec3d ray(cv::Point2d px) const;  // unit direction of the ray through a pixel
    Mat3 groundHomography() const;        // world z = 0 (x, y) -> frame pixels, h22 = 1
};

struct StructureInfo {
    enum Kind { Building = 0, Tree = 1, Pole = 2 };
    Kind kind = Building;
    int id = 0;          // 1-based, in the order of World3D::structures()
    double height = 0;   // top above the ground, world units
    cv::Point2d centre;  // ground position
};

// MOT class numbers of --structure-out (after MOT17's 1-12).
constexpr int kClassBuilding = 20, kClassTree = 21, kClassPole = 22;

struct Hit {
    enum Kind { None, Ground, Structure } kind = None;
    double t = 0;         // distance along the unit ray
    cv::Vec3d point;
    int structure = -1;   // index into structures() when kind == Structure
    bool roof = false;    // the top face of a building
};

struct StructureBox {
    int id = 0;
    int cls = kClassBuilding;
    cv::Rect2d box;  // frame px, cv::Rect convention (edges), of the visible samples
    int samples = 0; // visible samples (4 per pixel)
};

struct Frame3D {
    cv::Mat bgr;                       // CV_8UC3
    std::vector<ObjectBox> objects;    // visible movers (parked ones flagged)
    std::vector<StructureBox> structures;
};

class World3D {
public:
    // Plans camera, town and movers; builds the textures. Deterministic for
    // (still, cfg). Throws std::invalid_argument on a bad config.
    World3D(const cv::Mat& still_bgr8, const Scene3DConfig& cfg);
    ~World3D();
    World3D(const World3D&) = delete;
    World3D& operator=(const World3D&) = delete;

    const Scene3DConfig& config() const { return cfg_; }
    int frames() const { return cfg_.frames; }
    const Camera3D& camera(int k, bool intended = false) const { return intended ? intended_.at(k) : truth_.at(k); }
    std::vector<Mat3> groundPath(bool intended) const;
    const ObjectScene& objects() const { return objects_; }
    const std::vector<StructureInfo>& structures() const;
    double nominalScale() const { return s0_; }  // frame px per world unit at the frame centre (intended, frame 0)

    // Nearest hit of a ray (movers are not hit: they are ground texture).
    Hit cast(const cv::Vec3d& origin, const cv::Vec3d& dir) const;
    // Frame k with its ground truth; noise seeded by (seed, k).
    Frame3D render(int k, bool with_noise = true, bool intended = false) const;

private:
    struct Impl;
    Scene3DConfig cfg_;
    std::vector<Camera3D> truth_, intended_;
    ObjectScene objects_;
    double s0_ = 1.0;
    std::unique_ptr<Impl> impl_;
};

}  // namespace aeroeval
