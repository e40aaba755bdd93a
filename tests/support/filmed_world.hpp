// filmed_world.hpp — frames of a textured world (textured_world.hpp) filmed
// by a camera whose path is known: frame k shows the world through the
// similarity W_k (frame k's centred pixels -> frame 0's), frame 0's window
// starting at `origin` in the world. The border-fill tests (core and plugin)
// compare what they render with the world itself.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

// A camera view: the rotation `angle` (radians) about the frame centre and
// the translation (tx, ty), in centred pixel coordinates (aerostab's
// Similarity with scale 1; kept apart from core so ABI tests can use it).
struct View {
    double angle = 0, tx = 0, ty = 0;
    // The same map in OpenCV pixel coordinates of a w x h frame.
    cv::Matx23d pixel_affine(int w, int h) const {
        const double c = std::cos(angle), s = std::sin(angle), cx = (w - 1) * 0.5, cy = (h - 1) * 0.5;
        return {c, -s, tx + cx - c * cx + s * cy, s, c, ty + cy - s * cx - c * cy};
    }
};

struct FilmedWorld {
    cv::Mat world;              // BGR
    cv::Point2d origin;         // frame 0's top-left pixel in the world
    cv::Size frame;
    std::vector<View> views;  // W_k

    // Frame k as the camera sees `img` (the world, or a layer of the same size).
    cv::Mat film(const cv::Mat& img, size_t k, int interpolation = cv::INTER_LINEAR) const {
        cv::Matx23d a = views[k].pixel_affine(frame.width, frame.height);  // frame k px -> frame 0 px
        a(0, 2) += origin.x;
        a(1, 2) += origin.y;
        cv::Mat out;
        cv::warpAffine(img, out, a, frame, interpolation | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
        return out;
    }
    // What a camera held at frame 0's view shows: the world's window at origin.
    cv::Mat truth(const cv::Mat& img) const {
        return img(cv::Rect(cv::Point(static_cast<int>(origin.x), static_cast<int>(origin.y)), frame)).clone();
    }
};

// A shaky hover: translations of about `amplitude` px and small rotations,
// smooth enough to look like a hand-held or wind-blown camera.
inline std::vector<View> shaky_views(size_t n, double amplitude, double angle = 0.01) {
    std::vector<View> v;
    for (size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k);
        v.push_back(View{angle * std::sin(0.9 * t + 0.3), amplitude * std::sin(0.7 * t) + 0.4 * amplitude * std::sin(1.9 * t),
                         amplitude * std::cos(0.55 * t + 1.0) - amplitude * std::cos(1.0)});
    }
    v[0] = View{};
    return v;
}
