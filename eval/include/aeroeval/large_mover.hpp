// large_mover.hpp — one large textured object crossing a weakly textured
// world: the clip where a stabilizer that trusts the majority of its corners
// follows the object instead of the ground (synth --scene large-mover,
// large-mover-pan).
//
// World: the still blurred (Gaussian, sigma 1 world px) and its contrast cut
// to 50 % about its mean: the mover carries most corners (> 70 % of GFTT's),
// yet SIFT still registers frames without it (at 20 % it did not, and the
// measurement through B_t lost those frames).
// Object: a rectangle of `width_share` x `height_share` of the frame (at the
// nominal view scale; 0.5 x 0.8 = 40 % of the frame), textured with a patch of
// the ORIGINAL still (turned 180 degrees, contrast stretched to the full
// range), so it carries most of the frame's corners. It moves along the
// frame's x axis through the vertical middle of the INTENDED view: outside
// on the left until frame 0.1 n, then at constant speed, outside on the right
// from frame 0.9 n; it covers its full share while wholly inside the frame.
// It lives in world coordinates and is drawn before the camera warp (world
// phase), so shake moves it with the ground. No file I/O.
#pragma once

#include "aeroeval/camera.hpp"
#include "aeroeval/synth.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace aeroeval {

struct LargeMoverConfig {
    double width_share = 0.5;   // of the frame width
    double height_share = 0.8;  // of the frame height
    double enter = 0.1, leave = 0.9;  // shares of the clip: starts entering, has left
    double world_blur_sigma = 1.0;    // world px
    double world_contrast = 0.5;      // kept share of the still's contrast
};

struct LargeMoverPlan {
    std::vector<cv::Point2d> centre;  // per frame, world px
    cv::Size2d size;                  // world px
    cv::Mat texture;                  // CV_32FC3, BGR [0,255], one texel per world px (about)
    double speed = 0;                 // output px per frame in the intended view
};

// The weakly textured world (CV_8UC3) made from the still.
cv::Mat weakWorld(const cv::Mat& still_bgr8, const LargeMoverConfig& cfg = {});

// Plans the object for a planned path (rotation-free intended views).
LargeMoverPlan planLargeMover(const cv::Mat& still_bgr8, const SynthPath& path, const LargeMoverConfig& cfg = {});

class LargeMoverLayer : public SceneLayer {
public:
    explicit LargeMoverLayer(LargeMoverPlan plan) : plan_(std::move(plan)) {}
    bool hasWorldPhase() const override { return true; }
    void renderWorld(cv::Mat& world_f32, const Mat3& world_to_image, int frame_index) const override;
    const LargeMoverPlan& plan() const { return plan_; }

private:
    LargeMoverPlan plan_;
};

// The object's box in frame k (cv::Rect convention: edges, 0-based), clipped
// to the frame; empty when it is not inside. `visibility` = clipped area /
// whole area.
cv::Rect2d largeMoverBox(const LargeMoverPlan& plan, const Mat3& world_to_frame, cv::Size frame, int k,
                         double& visibility);

}  // namespace aeroeval
