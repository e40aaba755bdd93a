// compensator.hpp — pass 2's per-frame step: warp frame k by its planned
// correction.
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/border_filler.hpp"
#include "aerostab/planar.hpp"
#include "aerostab/render_plan.hpp"

namespace aerostab {

class Compensator {
public:
    // interpolation: cv::INTER_NEAREST, INTER_LINEAR or INTER_CUBIC.
    Compensator(RenderPlan plan, std::unique_ptr<BorderFiller> border, int width, int height, int interpolation);
    // in/out: 8-bit frames of the plan's size; index must be inside the plan.
    void render(const cv::Mat& in, cv::Mat& out, int64_t index) const;
    // A planar frame: plane i of `in` (geometry[i]: its subsampling, siting,
    // depth and black) is warped into out[i] by the frame's correction
    // expressed in that plane's pixels (plane_affine), with the same border
    // as render(). Each plane must have plane_size() of the plan's frame
    // size and the depth of its bits; out[i] are written in place.
    void render_planes(const std::vector<cv::Mat>& in, std::vector<cv::Mat>& out,
                       const std::vector<PlaneGeometry>& geometry, int64_t index) const;
    const RenderPlan& plan() const { return plan_; }
    int64_t frame_count() const { return static_cast<int64_t>(plan_.corrections.size()); }

private:
    RenderPlan plan_;
    std::unique_ptr<BorderFiller> border_;
    int width_, height_, interpolation_;
};

}  // namespace aerostab
