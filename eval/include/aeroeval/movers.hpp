// movers.hpp — moving vehicles and people (and parked vehicles) in the
// synthetic world, with their ground truth.
//
// Objects live in world coordinates (still pixels) and are drawn into the
// world image before the camera warp (SceneLayer world phase, synth.hpp), so
// camera shake moves them exactly like the ground under them. Sizes and
// speeds are given in output pixels at the clip's nominal view scale s0
// (frame px per world px at zoom 1); world figures are those divided by s0.
//
// Streets: one random street direction per clip (within 15 degrees of the
// frame axes); vehicle headings (moving and
// parked) are that direction or a multiple of 90 degrees from it, plus a few
// degrees of scatter. People walk in any direction.
//
// Moving objects: each has an anchor frame t_a and an anchor point P (a
// random point well inside the intended view of frame t_a) and is integrated
// forward and backward in time from there along an arc of constant curvature
// (0 for straight paths; radius >= 150 output px for curved vehicle paths,
// >= 40 for people). Pairs of vehicles (and of people) share an anchor point
// with headings ~90 degrees apart and anchor frames 8-30 frames apart: their
// paths cross at P. A share of the movers stop: they arrive at P at t_a
// (decelerating linearly over 20 frames), stand for 40-100 frames and drive
// off again (20 frames of acceleration). Fast movers enter and leave the
// view. Parked vehicles never move. Everything is deterministic for the seed
// (own random stream, independent of the camera shake's).
//
// Large vehicles (--large): 90-130 px long, 0.3 x as wide, 1-2 px/frame,
// straight, anchored near the view centre (they fill much of the frame: the
// case where a stabilizer locks onto the mover instead of the ground).
//
// Look: vehicles are rounded rectangles in one of a few car colours (white,
// black, greys, red, blue...), with dark windshield and rear window, a lighter
// roof and darker sides; people are ellipses (across the walking direction
// wider than along it) in a clothing colour with a dark head. Both cast a
// small soft shadow (fixed sun direction per clip) that is not part of the
// box. Drawn with 4x4 supersampling (anti-aliased coverage).
//
// Ground truth (objectBoxes): per frame, the axis-aligned box in frame pixels
// of the object's footprint (vehicle rectangle, person ellipse) under the
// world->frame camera, clipped to the frame (boxes less than 1 px wide or
// tall inside the frame are dropped); `visibility` = clipped area /
// unclipped area. Occlusion between objects is not modelled in visibility.
#pragma once

#include "aeroeval/camera.hpp"
#include "aeroeval/synth.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace aeroeval {

enum class ObjectKind { Vehicle, Person };

struct MoverConfig {
    int vehicles = 0;  // moving vehicles
    int people = 0;    // moving people
    int parked = 0;    // parked (static) vehicles
    int large = 0;     // large moving vehicles (buses, trucks), after the other vehicles
    // Output px at the nominal view scale.
    double vehicle_len_lo = 15.0, vehicle_len_hi = 25.0;
    double vehicle_speed_lo = 0.5, vehicle_speed_hi = 4.0;  // px/frame
    double large_len_lo = 90.0, large_len_hi = 130.0;       // px; width 0.3 x length
    double large_speed_lo = 1.0, large_speed_hi = 2.0;      // px/frame
    double person_size_lo = 4.0, person_size_hi = 7.0;
    double person_speed_lo = 0.3, person_speed_hi = 1.2;  // px/frame
    double stop_share = 0.3;   // share of (unpaired) movers that stop once
    double curve_share = 0.4;  // share of (unpaired) movers on curved paths
    double cross_share = 0.5;  // share of movers in crossing pairs
    // Below this speed (output px/frame) a mover counts as stopped (MOT consider = 0).
    double moving_min_speed = 0.2;
    // Below this visible share (box clipped by the frame) a mover gets consider = 0.
    double min_visibility = 0.5;
    bool any() const { return vehicles > 0 || people > 0 || parked > 0 || large > 0; }
};

struct SceneObject {
    int id = 0;  // 1-based: moving vehicles, large vehicles, moving people, then parked vehicles
    ObjectKind kind = ObjectKind::Vehicle;
    bool parked = false;
    double length = 0, width = 0;  // world px (person: along x across the walking direction)
    cv::Vec3f colour;              // BGR, body / clothing
    std::vector<cv::Point2d> pos;  // per frame, world px (centre of the footprint)
    std::vector<double> heading;   // per frame, radians (direction of travel / of the front)
    std::vector<double> speed;     // per frame, output px per frame
};

struct ObjectScene {
    std::vector<SceneObject> objects;
    double s0 = 1.0;
    cv::Point2d shadow;  // world px offset of the shadow per world px of object width
    int frames = 0;
};

// Plans the objects for a planned camera path. Deterministic for (cfg, path, seed).
ObjectScene planObjects(const MoverConfig& cfg, const SynthPath& path, uint64_t seed);

// Draws the objects into the world (before the camera warp).
class ObjectLayer : public SceneLayer {
public:
    explicit ObjectLayer(ObjectScene scene) : scene_(std::move(scene)) {}
    bool hasWorldPhase() const override { return true; }
    void renderWorld(cv::Mat& world_f32, const Mat3& world_to_image, int frame_index) const override;
    const ObjectScene& scene() const { return scene_; }

private:
    ObjectScene scene_;
};

// One sample of object `o`'s look at world point `w` in frame k (the same
// shapes and colours ObjectLayer draws; world3d.cpp shades ground hits with
// it): Body (colour set), Shadow (`shadow` = ObjectScene::shadow) or None.
enum class ObjectSample { None, Body, Shadow };
ObjectSample sampleObject(const SceneObject& o, cv::Point2d shadow, int k, cv::Point2d w, cv::Vec3f& colour);

struct ObjectBox {
    int frame = 0;  // 0-based frame index
    int id = 0;
    ObjectKind kind = ObjectKind::Vehicle;
    bool parked = false;
    // Edge coordinates, 0-based: the top-left corner of the top-left pixel is
    // (0,0), a box covering pixel columns i..j has x = i, width = j - i + 1
    // (the cv::Rect convention). Clipped to the frame.
    cv::Rect2d box;
    double visibility = 1.0;  // clipped area / unclipped area
    double speed = 0.0;       // output px per frame
    bool consider = true;     // moving (speed >= moving_min_speed) and visibility >= min_visibility
};

// Boxes of every object that is at least partly inside frame k (parked
// ones included, flagged). `cfg` supplies the consider thresholds.
std::vector<ObjectBox> objectBoxes(const ObjectScene& scene, const MoverConfig& cfg, const Mat3& world_to_frame,
                                   cv::Size frame, int k);

}  // namespace aeroeval
