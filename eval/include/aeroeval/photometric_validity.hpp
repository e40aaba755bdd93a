// photometric_validity.hpp — where an output frame shows what the world
// shows there: the frame compared with the ground-truth scene rendered
// through the frame's own registration to the world still (synth clips,
// whose world is a planar still). A pixel is valid when the two agree, so a
// correct border fill counts as picture and a black, smeared or ghosted one
// does not; the geometric masks (picture_mask.hpp) cannot tell those apart.
//
// The comparison is on grey levels after a Gaussian blur of sigma
// `blur_sigma` (1 px) of both images: the blur takes the sensor noise
// (sigma 1.5 levels in the synth clips, 0.4 after the blur) and the
// resampling of a stabilizer's warp (bilinear versus the renderer's bicubic)
// down to about a level; the tolerance (`tolerance`, 8 levels) then passes
// H.264's loss on the textured ground and fails borders, smears, seams off by
// more than about a pixel, and movers (they are not in the still: the input
// itself scores a little under 100%).
#pragma once

#include "aeroeval/camera.hpp"

#include <opencv2/core.hpp>

namespace aeroeval {

struct PhotometricOptions {
    double blur_sigma = 1.0;  // px
    double tolerance = 8.0;   // grey levels (8-bit)
};

// CV_8U, 255 where frame (BGR or grey, 8-bit) and truth (the same) agree.
cv::Mat photometricValidMask(const cv::Mat& frame, const cv::Mat& truth, const PhotometricOptions& opt = {});

}  // namespace aeroeval
