// border_filler.hpp — how the warp fills output pixels that no input pixel
// covers.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace aerostab {

class BorderFiller {
public:
    virtual ~BorderFiller() = default;
    virtual const char* name() const = 0;
    // out = in warped by the forward map m (input pixel -> output pixel).
    // `black` is what "black" means for this image: (0,0,0,255) for packed
    // RGBA, Y=16 / Cb=Cr=128 for a limited-range YUV plane, ... (fillers
    // that do not paint, such as replicate, ignore it).
    virtual void warp(const cv::Mat& in, cv::Mat& out, const cv::Matx23d& m, int interpolation,
                      const cv::Scalar& black) const = 0;
    // Black of a packed 8-bit frame: zero, with opaque alpha for 4 channels.
    static cv::Scalar packed_black(int channels) {
        return channels == 4 ? cv::Scalar(0, 0, 0, 255) : cv::Scalar::all(0);
    }
};

// Uncovered pixels are black.
class BlackBorder final : public BorderFiller {
public:
    const char* name() const override { return "black"; }
    void warp(const cv::Mat& in, cv::Mat& out, const cv::Matx23d& m, int interpolation,
              const cv::Scalar& black) const override;
};

// Uncovered pixels repeat the nearest edge pixel of the frame.
class ReplicateBorder final : public BorderFiller {
public:
    const char* name() const override { return "replicate"; }
    void warp(const cv::Mat& in, cv::Mat& out, const cv::Matx23d& m, int interpolation,
              const cv::Scalar& black) const override;
};

// "black", "replicate" or "crop". Crop-to-fit is a zoom, chosen in
// render_plan, over replicate: what the crop leaves uncovered is a sliver
// (a held view's overscan, render_plan.cpp; sub-pixel edges), which a
// repeated edge hides and black would show.
std::unique_ptr<BorderFiller> make_border_filler(const std::string& name);

}  // namespace aerostab
