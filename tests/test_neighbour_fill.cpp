// border=fill in core (neighbour_fill.hpp): a textured world filmed along a
// known shaky path, rendered as if the camera had held still at frame 0's
// view (C_k = W_k). The border that frame k does not cover must show the
// world as it is, the mask must say what each pixel is, and a vehicle driving
// along the border must not be pasted into other frames' borders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "aerostab/neighbour_fill.hpp"
#include "filmed_world.hpp"
#include "textured_world.hpp"

using namespace aerostab;

namespace {

FilmedWorld make_world(size_t n, double amplitude) {
    FilmedWorld w;
    w.world = textured_world(400, 480, 7);
    w.frame = cv::Size(320, 240);
    w.origin = {80, 80};
    w.views = shaky_views(n, amplitude);
    return w;
}

std::vector<FillFrame> frames_of(const FilmedWorld& w) {
    std::vector<FillFrame> f(w.views.size());
    for (size_t k = 0; k < f.size(); ++k) {
        f[k].view = Similarity::from_params(1.0, w.views[k].angle, w.views[k].tx, w.views[k].ty);
        f[k].correction = f[k].view;  // intended path: held at frame 0's view
    }
    return f;
}

// Mean absolute difference (all channels) over the pixels of `where`.
double mae(const cv::Mat& a, const cv::Mat& b, const cv::Mat& where) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar s = cv::mean(d, where);
    return (s[0] + s[1] + s[2]) / 3.0;
}

struct Rendered {
    cv::Mat out, mask;
};

Rendered render(const FilmedWorld& w, const std::vector<FillFrame>& frames, const FillParams& p, bool future,
                size_t k, const cv::Mat& world) {
    NeighbourFill fill(p, frames, w.frame.width, w.frame.height, {}, cv::INTER_LINEAR, future);
    // As a host feeds it: frames up to k + window, then frame k comes out.
    const size_t last = std::min(frames.size() - 1, k + static_cast<size_t>(p.window));
    for (size_t j = 0; j <= last; ++j) fill.push({w.film(world, j)}, static_cast<int64_t>(j));
    std::vector<cv::Mat> out;
    Rendered r;
    fill.render(static_cast<int64_t>(k), out, &r.mask);
    r.out = out[0];
    return r;
}

}  // namespace

TEST(NeighbourFill, FillsTheBorderWithTheScene) {
    const FilmedWorld w = make_world(21, 14.0);
    FillParams p;
    p.window = 10;
    const size_t k = 10;
    const Rendered r = render(w, frames_of(w), p, true, k, w.world);
    const cv::Mat truth = w.truth(w.world);
    const int filled = cv::countNonZero(r.mask == kMaskFilled), empty = cv::countNonZero(r.mask == kMaskEmpty);
    // Frame 10 sits ~14 px off frame 0's view: a border of thousands of pixels.
    EXPECT_GT(filled, 3000);
    EXPECT_LT(empty, 50) << "the neighbours cover the whole border";
    const double e_fill = mae(r.out, truth, r.mask == kMaskFilled);
    const double e_cur = mae(r.out, truth, r.mask == kMaskCurrent);
    std::printf("[ figures  ] filled %d px, empty %d px; error filled %.2f, current %.2f levels\n", filled, empty,
                e_fill, e_cur);
    EXPECT_LT(e_fill, 4.0);
    EXPECT_LT(e_cur, 4.0);
}

TEST(NeighbourFill, MaskSaysWhatEachPixelIs) {
    const FilmedWorld w = make_world(9, 14.0);
    FillParams p;
    p.window = 0;  // no neighbours: the border is the fallback's
    p.fallback = "black";
    const size_t k = 5;
    const Rendered r = render(w, frames_of(w), p, true, k, w.world);
    // Where frame k covers the output, independently: a white frame through its correction.
    cv::Mat cover;
    cv::warpAffine(cv::Mat(w.frame, CV_8U, cv::Scalar(255)), cover, frames_of(w)[k].correction.to_pixel_affine(w.frame.width, w.frame.height),
                   w.frame, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat inner, outer;  // one pixel away from the edge either side
    cv::erode(cover, inner, cv::Mat());
    cv::dilate(cover, outer, cv::Mat());
    EXPECT_EQ(cv::countNonZero((r.mask != kMaskCurrent) & inner), 0);
    EXPECT_EQ(cv::countNonZero((r.mask != kMaskEmpty) & ~outer), 0);
    EXPECT_EQ(cv::countNonZero(r.mask == kMaskFilled), 0);
    EXPECT_GT(cv::countNonZero(r.mask == kMaskEmpty), 1000);
    cv::Mat grey;
    cv::cvtColor(r.out, grey, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero(grey & (r.mask == kMaskEmpty)), 0) << "fallback black paints black";

    // Extrapolate: the empty pixels take a neighbouring colour, not black.
    p.fallback = "extrapolate";
    const Rendered e = render(w, frames_of(w), p, true, k, w.world);
    cv::cvtColor(e.out, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::mean(grey, e.mask == kMaskEmpty)[0], 40.0);
}

TEST(NeighbourFill, PastOnlyUsesNoLaterFrame) {
    const FilmedWorld w = make_world(12, 14.0);
    FillParams p;
    p.window = 6;
    // Later frames see a world painted red: none of it may show.
    cv::Mat red(w.world.size(), CV_8UC3, cv::Scalar(0, 0, 255));
    const auto frames = frames_of(w);
    const size_t k = 6;
    // Frame k is rendered right after it came, with one later frame already in the ring.
    NeighbourFill live(p, frames, w.frame.width, w.frame.height, {}, cv::INTER_LINEAR, false);
    std::vector<cv::Mat> out;
    cv::Mat mask;
    EXPECT_EQ(live.delay(), 0);
    for (size_t j = 0; j <= k; ++j) live.push({w.film(w.world, j)}, static_cast<int64_t>(j));
    live.push({w.film(red, k + 1)}, static_cast<int64_t>(k + 1));  // a later frame in the ring
    live.render(static_cast<int64_t>(k), out, &mask);
    EXPECT_GT(cv::countNonZero(mask == kMaskFilled), 500);
    EXPECT_LT(mae(out[0], w.truth(w.world), mask == kMaskFilled), 4.0);
}

TEST(NeighbourFill, LeavesMovingObjectsOutOfTheBorder) {
    // A vehicle (a 28 x 14 box of saturated magenta) drives along the top of
    // the world, over the band that frame k's output has to fill from its
    // neighbours. Its boxes in each frame's pixels are known (the log's tracks).
    const size_t n = 21, k = 10;
    FilmedWorld w = make_world(n, 14.0);
    const cv::Scalar magenta(255, 0, 255);
    std::vector<cv::Mat> filmed(n);
    auto frames = frames_of(w);
    for (size_t j = 0; j < n; ++j) {
        cv::Mat world = w.world.clone();
        // World position: along y = origin.y - 4 .. + 10 (over the top border strip), x advancing 12 px a frame.
        const cv::Rect2d car(w.origin.x + 20 + 12.0 * j, w.origin.y - 4, 28, 14);
        cv::rectangle(world, cv::Rect(car), magenta, cv::FILLED);
        filmed[j] = w.film(world, j);
        // The box in frame j's pixels: the world box through frame j's inverse view.
        const cv::Matx23d a = frames[j].view.inverse().to_pixel_affine(w.frame.width, w.frame.height);
        double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
        for (const cv::Point2d c : {car.tl(), car.br(), cv::Point2d(car.x, car.y + car.height),
                                    cv::Point2d(car.x + car.width, car.y)}) {
            const cv::Point2d q = c - w.origin - cv::Point2d(0.5, 0.5);
            const double u = a(0, 0) * q.x + a(0, 1) * q.y + a(0, 2) + 0.5, v = a(1, 0) * q.x + a(1, 1) * q.y + a(1, 2) + 0.5;
            x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
        }
        frames[j].excluded.push_back(cv::Rect2d(x0, y0, x1 - x0, y1 - y0));
    }
    const auto magenta_in_fill = [&](const std::vector<FillFrame>& fr) {
        FillParams p;
        p.window = 10;
        NeighbourFill fill(p, fr, w.frame.width, w.frame.height, {}, cv::INTER_LINEAR, true);
        for (size_t j = 0; j < n; ++j) fill.push({filmed[j]}, static_cast<int64_t>(j));
        std::vector<cv::Mat> out;
        cv::Mat mask;
        fill.render(static_cast<int64_t>(k), out, &mask);
        cv::Mat vivid;
        cv::inRange(out[0], cv::Scalar(180, 0, 180), cv::Scalar(255, 90, 255), vivid);
        return std::make_pair(cv::countNonZero(vivid & (mask == kMaskFilled)), cv::countNonZero(mask == kMaskFilled));
    };
    auto without = frames;
    for (auto& f : without) f.excluded.clear();
    const auto ghost = magenta_in_fill(without);
    const auto clean = magenta_in_fill(frames);
    std::printf("[ figures  ] vehicle pixels in the filled border: %d without exclusion, %d with (of %d filled)\n",
                ghost.first, clean.first, clean.second);
    ASSERT_GT(ghost.first, 60) << "the test must plant the vehicle where the fill takes pixels from";
    EXPECT_EQ(clean.first, 0);
}

TEST(NeighbourFill, RejectsBadParameters) {
    const std::vector<FillFrame> f(3);
    FillParams p;
    p.fallback = "mirror";
    EXPECT_THROW(NeighbourFill(p, f, 64, 48, {}, cv::INTER_LINEAR, true), std::invalid_argument);
    p = FillParams{};
    p.window = -1;
    EXPECT_THROW(NeighbourFill(p, f, 64, 48, {}, cv::INTER_LINEAR, true), std::invalid_argument);
    p = FillParams{};
    p.feather = 0;
    EXPECT_THROW(NeighbourFill(p, f, 64, 48, {}, cv::INTER_LINEAR, true), std::invalid_argument);
}
