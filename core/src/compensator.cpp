#include "aerostab/compensator.hpp"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace aerostab {

Compensator::Compensator(RenderPlan plan, std::unique_ptr<BorderFiller> border, int width, int height,
                         int interpolation)
    : plan_(std::move(plan)), border_(std::move(border)), width_(width), height_(height),
      interpolation_(interpolation) {
    if (!border_) throw std::invalid_argument("no border filler");
}

void Compensator::render(const cv::Mat& in, cv::Mat& out, int64_t index) const {
    if (index < 0 || index >= frame_count()) throw std::out_of_range("frame index outside the plan");
    if (in.cols != width_ || in.rows != height_) throw std::invalid_argument("frame size differs from the plan");
    border_->warp(in, out, plan_.corrections[index].to_pixel_affine(width_, height_), interpolation_,
                  BorderFiller::packed_black(in.channels()));
}

void Compensator::render_planes(const std::vector<cv::Mat>& in, std::vector<cv::Mat>& out,
                                const std::vector<PlaneGeometry>& geometry, int64_t index) const {
    if (index < 0 || index >= frame_count()) throw std::out_of_range("frame index outside the plan");
    if (in.size() != geometry.size() || out.size() != geometry.size())
        throw std::invalid_argument("plane count differs from the geometry");
    const cv::Matx23d m = plan_.corrections[index].to_pixel_affine(width_, height_);
    for (size_t i = 0; i < geometry.size(); ++i) {
        const PlaneGeometry& g = geometry[i];
        const int depth = g.bits == 8 ? CV_8U : CV_16U;
        const cv::Size size = plane_size(width_, height_, g);
        if (in[i].size() != size || out[i].size() != size)
            throw std::invalid_argument("plane size differs from the plan's frame size and subsampling");
        if (in[i].type() != CV_MAKETYPE(depth, 1) || out[i].type() != in[i].type())
            throw std::invalid_argument("plane depth differs from its bits per sample");
        border_->warp(in[i], out[i], plane_affine(m, g), interpolation_, g.black);
        // Bicubic overshoots at sharp edges; 16-bit samples would carry that
        // past the top of a 10-bit range (8-bit saturates by itself).
        if (depth == CV_16U && g.bits < 16 && interpolation_ == cv::INTER_CUBIC)
            cv::min(out[i], cv::Scalar::all((1 << g.bits) - 1), out[i]);
    }
}

}  // namespace aerostab
