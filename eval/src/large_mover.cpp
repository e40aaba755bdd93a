#include "aeroeval/large_mover.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aeroeval {
namespace {

// The object's texture: the still's middle, turned 180 degrees (so it does
// not sit over its own copy in the world) and stretched to the full range.
cv::Mat objectTexture(const cv::Mat& still, cv::Size2d size) {
    const int w = std::max(2, int(std::lround(size.width))), h = std::max(2, int(std::lround(size.height)));
    cv::Mat patch;
    if (w <= still.cols && h <= still.rows)
        patch = still(cv::Rect((still.cols - w) / 2, (still.rows - h) / 2, w, h)).clone();
    else
        cv::resize(still, patch, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    cv::rotate(patch, patch, cv::ROTATE_180);
    cv::Mat f;
    patch.convertTo(f, CV_32FC3);
    cv::normalize(f.reshape(1), f, 0, 255, cv::NORM_MINMAX);
    return f.reshape(3, h);
}

}  // namespace

cv::Mat weakWorld(const cv::Mat& still, const LargeMoverConfig& cfg) {
    if (still.empty() || still.type() != CV_8UC3) throw std::invalid_argument("weakWorld: expected a BGR 8-bit still");
    cv::Mat f, out;
    still.convertTo(f, CV_32FC3);
    cv::GaussianBlur(f, f, cv::Size(), cfg.world_blur_sigma);
    const cv::Scalar mean = cv::mean(f);
    f = (f - mean) * cfg.world_contrast + mean;
    f.convertTo(out, CV_8UC3);
    return out;
}

LargeMoverPlan planLargeMover(const cv::Mat& still, const SynthPath& path, const LargeMoverConfig& cfg) {
    const int n = path.frames();
    const cv::Size fs = path.frame_size;
    LargeMoverPlan p;
    const double w = cfg.width_share * fs.width, h = cfg.height_share * fs.height;  // output px
    p.size = cv::Size2d(w / path.s0, h / path.s0);
    p.texture = objectTexture(still, p.size);
    // From just outside on the left (centre -w/2) to just outside on the right.
    const double k_in = cfg.enter * n, k_out = cfg.leave * n;
    p.speed = (fs.width + w) / std::max(1.0, k_out - k_in);
    p.centre.resize(n);
    for (int k = 0; k < n; ++k) {
        const double t = std::clamp(k - k_in, 0.0, k_out - k_in);
        const cv::Point2d q(-0.5 * w + p.speed * t - 0.5, 0.5 * (fs.height - 1));
        p.centre[k] = apply(path.intended[k].inv(), q);
    }
    return p;
}

void LargeMoverLayer::renderWorld(cv::Mat& world, const Mat3& world_to_image, int k) const {
    const cv::Point2d c = plan_.centre.at(k);
    // texel (u, v) -> world: centre + (u + 0.5) * size / cols - size / 2 (pixel centres).
    const double sx = plan_.size.width / plan_.texture.cols, sy = plan_.size.height / plan_.texture.rows;
    const Mat3 tex_to_world(sx, 0, c.x - 0.5 * plan_.size.width + 0.5 * sx - 0.5, 0, sy,
                            c.y - 0.5 * plan_.size.height + 0.5 * sy - 0.5, 0, 0, 1);
    const Mat3 M = world_to_image * tex_to_world;
    // Only the rectangle's bounding box of the image is touched.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const cv::Point2d q : {cv::Point2d(-0.5, -0.5), cv::Point2d(plan_.texture.cols - 0.5, -0.5),
                                cv::Point2d(-0.5, plan_.texture.rows - 0.5),
                                cv::Point2d(plan_.texture.cols - 0.5, plan_.texture.rows - 0.5)}) {
        const cv::Point2d p = apply(M, q);
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    const cv::Rect roi = cv::Rect(cv::Point(int(std::floor(x0)), int(std::floor(y0))),
                                  cv::Point(int(std::ceil(x1)) + 1, int(std::ceil(y1)) + 1)) &
                         cv::Rect(0, 0, world.cols, world.rows);
    if (roi.empty()) return;
    cv::Mat dst = world(roi);
    const Mat3 A = translation(-roi.x, -roi.y) * M;
    const cv::Matx23d affine(A(0, 0), A(0, 1), A(0, 2), A(1, 0), A(1, 1), A(1, 2));
    cv::warpAffine(plan_.texture, dst, cv::Mat(affine), dst.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

cv::Rect2d largeMoverBox(const LargeMoverPlan& plan, const Mat3& world_to_frame, cv::Size frame, int k,
                         double& visibility) {
    const cv::Point2d c = plan.centre.at(k);
    const double hw = 0.5 * plan.size.width, hh = 0.5 * plan.size.height;
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    // Rectangle edges in world px are centre +- half size; +0.5 turns pixel
    // centres into the cv::Rect edge convention.
    for (const cv::Point2d d : {cv::Point2d(-hw, -hh), cv::Point2d(hw, -hh), cv::Point2d(hw, hh), cv::Point2d(-hw, hh)}) {
        const cv::Point2d p = apply(world_to_frame, c + d);
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    const cv::Rect2d whole(x0 + 0.5, y0 + 0.5, x1 - x0, y1 - y0);
    const cv::Rect2d clipped = whole & cv::Rect2d(0, 0, frame.width, frame.height);
    visibility = whole.area() > 0 ? clipped.area() / whole.area() : 0.0;
    if (clipped.width < 1 || clipped.height < 1) return {};
    return clipped;
}

}  // namespace aeroeval
