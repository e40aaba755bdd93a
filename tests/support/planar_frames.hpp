// planar_frames.hpp — planar YUV frames for the plugin tests: made from BGR
// with cv::cvtColor (BT.601 limited range; OpenCV's 4:2:0 takes the top-left
// pixel of each 2x2 block, so its chroma is top-left sited), and their
// aerostab_frame descriptions.
#pragma once

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab_plugin.h"

namespace planar_test {

// Y, Cb, Cr planes (each its own contiguous cv::Mat), 8-bit (CV_8U) or 10-bit (CV_16U).
struct Yuv {
    std::array<cv::Mat, 3> p;
    aerostab_pixfmt fmt = AEROSTAB_PIX_YUV420P;
};

// 4:2:0 of a BGR frame with even size, as cvtColor makes it.
inline Yuv to_yuv420(const cv::Mat& bgr) {
    cv::Mat i420;
    cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
    const int w = bgr.cols, h = bgr.rows;
    Yuv y;
    y.p[0] = i420.rowRange(0, h).clone();
    y.p[1] = cv::Mat(h / 2, w / 2, CV_8U, i420.ptr(h)).clone();
    y.p[2] = cv::Mat(h / 2, w / 2, CV_8U, i420.ptr(h) + (w / 2) * (h / 2)).clone();
    return y;
}

// The same picture in 10 bits: samples x4 (what a 10-bit encode of it holds).
inline Yuv to_10bit(const Yuv& y8) {
    Yuv y;
    y.fmt = y8.fmt == AEROSTAB_PIX_YUV420P ? AEROSTAB_PIX_YUV420P10
            : y8.fmt == AEROSTAB_PIX_YUV422P ? AEROSTAB_PIX_YUV422P10
                                             : AEROSTAB_PIX_YUV444P10;
    for (int i = 0; i < 3; ++i) y8.p[i].convertTo(y.p[i], CV_16U, 4.0);
    return y;
}

// Empty planes shaped like `like` (the output of a render).
inline Yuv like(const Yuv& y) {
    Yuv o;
    o.fmt = y.fmt;
    for (int i = 0; i < 3; ++i) o.p[i] = cv::Mat(y.p[i].size(), y.p[i].type(), cv::Scalar::all(0));
    return o;
}

inline aerostab_frame desc(Yuv& y, int64_t index, double fps = 25.0) {
    aerostab_frame f{};
    f.width = y.p[0].cols;
    f.height = y.p[0].rows;
    f.pixfmt = y.fmt;
    f.index = index;
    f.timestamp = index / fps;
    for (int i = 0; i < 3; ++i) {
        f.planes[i] = y.p[i].data;
        f.plane_stride[i] = static_cast<int32_t>(y.p[i].step);
    }
    return f;
}

inline aerostab_stream_info info(int w, int h, aerostab_pixfmt fmt, int64_t frames, int32_t range = AEROSTAB_RANGE_LIMITED,
                                 int32_t siting = AEROSTAB_CHROMA_TOPLEFT) {
    aerostab_stream_info s{};
    s.width = w;
    s.height = h;
    s.pixfmt = fmt;
    s.fps_num = 25;
    s.fps_den = 1;
    s.frame_count = frames;
    s.color_range = range;
    s.chroma_siting = siting;
    return s;
}

}  // namespace planar_test
