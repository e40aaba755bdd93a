// planar.hpp — planar YUV frames (Y, Cb, Cr in separate planes, chroma
// possibly subsampled), as video decoders give them: where each plane's
// samples sit on the luma grid, how a frame's warp maps into a plane, and the
// luma plane as the grey image the analysis works on. No colour conversion
// anywhere: planes are warped as they are.
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace aerostab {

// Where the samples of a 2x subsampled chroma plane sit on the luma grid
// (ITU-T H.273 chroma_sample_loc_type; FFmpeg's AVChromaLocation).
enum class ChromaSiting {
    Left,        // on the even luma columns, vertically midway between two rows: MPEG-2, H.264, HEVC (type 0, the default)
    Center,      // midway between columns and rows: JPEG, MPEG-1 (type 1)
    TopLeft,     // on the even columns and rows (type 2)
    Top,         // midway between columns, on the even rows (type 3)
    BottomLeft,  // on the even columns, on the odd rows (type 4)
    Bottom       // midway between columns, on the odd rows (type 5)
};

struct PlaneGeometry {
    int sub_x = 1, sub_y = 1;   // subsampling factor: 1 (full resolution) or 2
    double x0 = 0.0, y0 = 0.0;  // where the plane's sample (0,0) sits, in luma pixels
    int bits = 8;               // 8: CV_8U samples; 9..16: CV_16U samples 0 .. 2^bits-1
    cv::Scalar black;           // what uncovered pixels get with border black/crop
};

// Y, Cb, Cr of frames whose chroma is subsampled by 2^shift_x horizontally
// and 2^shift_y vertically (each 0 or 1), with `bits` per sample. Black is
// Y=16, Cb=Cr=128 in limited range, Y=0 in full range (scaled by 2^(bits-8)).
std::array<PlaneGeometry, 3> yuv_planes(int shift_x, int shift_y, ChromaSiting siting, bool full_range, int bits);

// Size of plane g of a width x height frame: divided by the subsampling,
// rounded up (FFmpeg's AV_CEIL_RSHIFT), so odd sizes keep their last column.
cv::Size plane_size(int width, int height, const PlaneGeometry& g);

// The forward map m of a frame in luma pixels (input -> output; OpenCV's
// convention, sample i at coordinate i) in the pixels of plane g:
// S⁻¹·m·S, where S(c) = (sub_x·c.x + x0, sub_y·c.y + y0) takes plane pixels
// to luma pixels. A pure translation t becomes t/sub; the siting offset
// matters wherever m rotates or scales.
cv::Matx23d plane_affine(const cv::Matx23d& m, const PlaneGeometry& g);

// The luma plane y (CV_8U, or CV_16U with `bits` 9..16) as the 8-bit grey
// image the analysis and the detector take: limited range (16..235) is
// stretched to 0..255, so that it matches the grey of the same picture
// converted to RGB (the thresholds were tuned on that); full range 8-bit is
// y itself (no copy), deeper samples are scaled to 8 bits.
cv::Mat luma_to_grey(const cv::Mat& y, bool full_range, int bits);

}  // namespace aerostab
