#include "aerostab/planar.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>

namespace aerostab {

std::array<PlaneGeometry, 3> yuv_planes(int shift_x, int shift_y, ChromaSiting siting, bool full_range, int bits) {
    if (shift_x < 0 || shift_x > 1 || shift_y < 0 || shift_y > 1)
        throw std::invalid_argument("chroma subsampling must be 1 or 2");
    if (bits < 8 || bits > 16) throw std::invalid_argument("bits per sample must be 8..16");
    const double scale = std::ldexp(1.0, bits - 8);
    std::array<PlaneGeometry, 3> p;
    for (auto& g : p) g.bits = bits;
    p[0].black = cv::Scalar::all(full_range ? 0.0 : 16.0 * scale);
    // Offsets of a 2x subsampled sample inside the 2x2 luma block it stands for.
    double ox = 0.0, oy = 0.5;
    switch (siting) {
    case ChromaSiting::Left: ox = 0.0; oy = 0.5; break;
    case ChromaSiting::Center: ox = 0.5; oy = 0.5; break;
    case ChromaSiting::TopLeft: ox = 0.0; oy = 0.0; break;
    case ChromaSiting::Top: ox = 0.5; oy = 0.0; break;
    case ChromaSiting::BottomLeft: ox = 0.0; oy = 1.0; break;
    case ChromaSiting::Bottom: ox = 0.5; oy = 1.0; break;
    }
    for (int i = 1; i < 3; ++i) {
        p[i].sub_x = 1 << shift_x;
        p[i].sub_y = 1 << shift_y;
        p[i].x0 = shift_x ? ox : 0.0;
        p[i].y0 = shift_y ? oy : 0.0;
        p[i].black = cv::Scalar::all(128.0 * scale);
    }
    return p;
}

cv::Size plane_size(int width, int height, const PlaneGeometry& g) {
    return {(width + g.sub_x - 1) / g.sub_x, (height + g.sub_y - 1) / g.sub_y};
}

cv::Matx23d plane_affine(const cv::Matx23d& m, const PlaneGeometry& g) {
    // m(x) = A x + t, S(c) = D c + o  =>  S⁻¹(m(S(c))) = D⁻¹ A D c + D⁻¹ (A o + t - o).
    const double sx = g.sub_x, sy = g.sub_y, ox = g.x0, oy = g.y0;
    const double tx = m(0, 0) * ox + m(0, 1) * oy + m(0, 2) - ox;
    const double ty = m(1, 0) * ox + m(1, 1) * oy + m(1, 2) - oy;
    return {m(0, 0), m(0, 1) * sy / sx, tx / sx, m(1, 0) * sx / sy, m(1, 1), ty / sy};
}

cv::Mat luma_to_grey(const cv::Mat& y, bool full_range, int bits) {
    if (y.channels() != 1) throw std::invalid_argument("luma plane must have one channel");
    if (bits == 8) {
        if (y.depth() != CV_8U) throw std::invalid_argument("8-bit luma plane must be CV_8U");
        if (full_range) return y;
        static const cv::Mat lut = [] {
            cv::Mat t(1, 256, CV_8U);
            for (int i = 0; i < 256; ++i) t.at<uint8_t>(i) = cv::saturate_cast<uint8_t>((i - 16) * 255.0 / 219.0);
            return t;
        }();
        cv::Mat out;
        cv::LUT(y, lut, out);
        return out;
    }
    if (bits < 9 || bits > 16 || y.depth() != CV_16U) throw std::invalid_argument("deep luma plane must be CV_16U, 9..16 bits");
    // One table for every 2^bits code (values above the range clamp to its top).
    const int n = 1 << bits;
    const double lo = full_range ? 0.0 : 16.0 * (n / 256), span = full_range ? n - 1.0 : 219.0 * (n / 256);
    std::vector<uint8_t> lut(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) lut[static_cast<size_t>(i)] = cv::saturate_cast<uint8_t>((i - lo) * 255.0 / span);
    cv::Mat out(y.size(), CV_8U);
    for (int r = 0; r < y.rows; ++r) {
        const uint16_t* s = y.ptr<uint16_t>(r);
        uint8_t* d = out.ptr<uint8_t>(r);
        for (int c = 0; c < y.cols; ++c) d[c] = lut[std::min<int>(s[c], n - 1)];
    }
    return out;
}

}  // namespace aerostab
