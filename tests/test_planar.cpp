// Planar YUV in core: plane geometry, the chroma map S⁻¹·M·S, the per-plane
// warp (alignment of chroma with luma, borders, 10-bit) and luma as grey.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "aerostab/compensator.hpp"
#include "aerostab/planar.hpp"

using namespace aerostab;

namespace {

const ChromaSiting kSitings[] = {ChromaSiting::Left,  ChromaSiting::Center,     ChromaSiting::TopLeft,
                                 ChromaSiting::Top,   ChromaSiting::BottomLeft, ChromaSiting::Bottom};

cv::Point2d apply(const cv::Matx23d& m, cv::Point2d p) {
    return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

// A plan of one frame whose correction is `c`.
RenderPlan one_frame(const Similarity& c) {
    RenderPlan p;
    p.views = p.intended = p.corrections = {c};
    return p;
}

// A smooth vertical edge at luma x = 101.3 (0 left, 1 right).
double edge(double x) { return 0.5 + 0.5 * std::tanh((x - 101.3) / 2.5); }

// Planes of a w x h frame, sampled from the edge where each plane's samples
// sit: Y goes lo -> hi, Cr hi -> lo (a colour edge), Cb stays flat.
std::vector<cv::Mat> edge_planes(int w, int h, const std::array<PlaneGeometry, 3>& g) {
    std::vector<cv::Mat> p(3);
    for (int i = 0; i < 3; ++i) {
        const cv::Size s = plane_size(w, h, g[i]);
        const double top = g[i].bits == 8 ? 1.0 : 4.0;
        p[i].create(s, g[i].bits == 8 ? CV_8U : CV_16U);
        for (int r = 0; r < s.height; ++r)
            for (int c = 0; c < s.width; ++c) {
                const double e = edge(g[i].sub_x * c + g[i].x0);
                const double v = i == 0 ? 30 + 190 * e : i == 2 ? 220 - 180 * e : 128;
                if (g[i].bits == 8) p[i].at<uint8_t>(r, c) = cv::saturate_cast<uint8_t>(v * top);
                else p[i].at<uint16_t>(r, c) = cv::saturate_cast<uint16_t>(v * top);
            }
    }
    return p;
}

// Where along plane row r the values cross the midpoint of lo..hi, in plane pixels (-1 if nowhere).
double crossing(const cv::Mat& plane, int r, double mid) {
    cv::Mat row;
    plane.row(r).convertTo(row, CV_64F);
    for (int c = 0; c + 1 < row.cols; ++c) {
        const double a = row.at<double>(c) - mid, b = row.at<double>(c + 1) - mid;
        if (a == 0) return c;
        if ((a < 0) != (b < 0)) return c + a / (a - b);
    }
    return -1;
}

// The output edge in luma pixels at output row y: the x with M⁻¹(x, y).x = 101.3.
double true_edge(const cv::Matx23d& m, double y) {
    const cv::Matx33d M(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), 0, 0, 1);
    const cv::Matx33d inv = M.inv();
    // inv(0,0) x + inv(0,1) y + inv(0,2) = 101.3
    return (101.3 - inv(0, 1) * y - inv(0, 2)) / inv(0, 0);
}

// Largest distance between where Y and Cr put the edge after the warp, and
// the true edge, over the middle rows, in luma pixels.
struct EdgeError {
    double luma = 0, chroma = 0;
};
EdgeError edge_error(const std::vector<cv::Mat>& out, const std::array<PlaneGeometry, 3>& g, const cv::Matx23d& m) {
    EdgeError e;
    const double s = g[0].bits == 8 ? 1.0 : 4.0;
    for (int r = out[0].rows / 4; r < 3 * out[0].rows / 4; ++r) {
        const double x = crossing(out[0], r, 125 * s);
        EXPECT_GE(x, 0) << "no luma edge on row " << r;
        e.luma = std::max(e.luma, std::abs(x - true_edge(m, r)));
    }
    for (int r = out[2].rows / 4; r < 3 * out[2].rows / 4; ++r) {
        const double xc = crossing(out[2], r, 130 * s);
        EXPECT_GE(xc, 0) << "no chroma edge on row " << r;
        const double x = g[2].sub_x * xc + g[2].x0, y = g[2].sub_y * r + g[2].y0;  // in luma pixels
        e.chroma = std::max(e.chroma, std::abs(x - true_edge(m, y)));
    }
    return e;
}

}  // namespace

TEST(Planar, GeometryOfTheFormats) {
    const auto p420 = yuv_planes(1, 1, ChromaSiting::Left, false, 8);
    EXPECT_EQ(plane_size(641, 481, p420[0]), cv::Size(641, 481));
    EXPECT_EQ(plane_size(641, 481, p420[1]), cv::Size(321, 241));  // rounded up
    EXPECT_EQ(p420[1].x0, 0.0);
    EXPECT_EQ(p420[1].y0, 0.5);
    EXPECT_EQ(p420[0].black, cv::Scalar::all(16));
    EXPECT_EQ(p420[2].black, cv::Scalar::all(128));
    const auto p422 = yuv_planes(1, 0, ChromaSiting::Center, true, 10);
    EXPECT_EQ(plane_size(641, 481, p422[2]), cv::Size(321, 481));
    EXPECT_EQ(p422[2].x0, 0.5);
    EXPECT_EQ(p422[2].y0, 0.0);  // not subsampled vertically: no vertical offset
    EXPECT_EQ(p422[0].black, cv::Scalar::all(0));
    EXPECT_EQ(p422[1].black, cv::Scalar::all(512));
    EXPECT_EQ(yuv_planes(0, 0, ChromaSiting::Left, false, 10)[0].black, cv::Scalar::all(64));
    EXPECT_THROW(yuv_planes(2, 1, ChromaSiting::Left, false, 8), std::invalid_argument);
}

// A chroma sample maps to the chroma position of where its luma point maps:
// S(plane_affine(m)(c)) = m(S(c)) for every siting.
TEST(Planar, ChromaMapIsTheLumaMapInChromaPixels) {
    const cv::Matx23d m = Similarity::from_params(1.07, 0.09, 6.5, -3.25).to_pixel_affine(640, 480);
    for (const ChromaSiting s : kSitings)
        for (const auto& g : {yuv_planes(1, 1, s, false, 8)[1], yuv_planes(1, 0, s, false, 8)[1]}) {
            const cv::Matx23d mc = plane_affine(m, g);
            for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(17.5, 3), cv::Point2d(319, 239)}) {
                const cv::Point2d luma(g.sub_x * c.x + g.x0, g.sub_y * c.y + g.y0);
                const cv::Point2d want = apply(m, luma), got = apply(mc, c);
                EXPECT_NEAR(g.sub_x * got.x + g.x0, want.x, 1e-9);
                EXPECT_NEAR(g.sub_y * got.y + g.y0, want.y, 1e-9);
            }
        }
    // A pure translation is halved, whatever the siting; full-resolution planes keep the map.
    const cv::Matx23d t(1, 0, 8, 0, 1, -6);
    const cv::Matx23d tc = plane_affine(t, yuv_planes(1, 1, ChromaSiting::Center, false, 8)[1]);
    EXPECT_NEAR(tc(0, 2), 4.0, 1e-12);
    EXPECT_NEAR(tc(1, 2), -3.0, 1e-12);
    const cv::Matx23d same = plane_affine(m, yuv_planes(0, 0, ChromaSiting::Left, false, 8)[1]);
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(same.val[i], m.val[i]);
}

// After rotation, zoom and translation the colour edge is where the luma
// edge is, for each siting and for 8 and 10 bits. The zoom is large (1.8) so
// that a wrong siting offset would show: it moves chroma by (zoom-1)·offset.
TEST(Planar, ChromaEdgeStaysOnTheLumaEdge) {
    const int w = 200, h = 120;
    const Similarity c = Similarity::from_params(1.8, 0.06, 7.3, -4.1);
    const cv::Matx23d m = c.to_pixel_affine(w, h);
    for (const int bits : {8, 10})
        for (const ChromaSiting s : kSitings) {
            const auto g = yuv_planes(1, 1, s, false, bits);
            const Compensator comp(one_frame(c), make_border_filler("black"), w, h, cv::INTER_LINEAR);
            const std::vector<cv::Mat> in = edge_planes(w, h, g);
            std::vector<cv::Mat> out(3);
            for (int i = 0; i < 3; ++i) out[i].create(in[i].size(), in[i].type());
            comp.render_planes(in, out, {g.begin(), g.end()}, 0);
            const EdgeError e = edge_error(out, g, m);
            std::printf("[ figures  ] %2d-bit siting %d: edge error luma %.3f px, chroma %.3f px\n", bits, int(s), e.luma,
                        e.chroma);
            EXPECT_LT(e.luma, 0.08) << "bits " << bits << " siting " << int(s);
            EXPECT_LT(e.chroma, 0.15) << "bits " << bits << " siting " << int(s);
        }
    // The test can tell: the same data warped as if it were centre-sited
    // (offsets ignored in the map) misplaces left-sited chroma.
    auto g = yuv_planes(1, 1, ChromaSiting::Left, false, 8);
    const std::vector<cv::Mat> in = edge_planes(w, h, g);
    auto wrong = g;
    wrong[1].x0 = wrong[2].x0 = 0.5;
    std::vector<cv::Mat> out(3);
    for (int i = 0; i < 3; ++i) out[i].create(in[i].size(), in[i].type());
    Compensator(one_frame(c), make_border_filler("black"), w, h, cv::INTER_LINEAR)
        .render_planes(in, out, {wrong.begin(), wrong.end()}, 0);
    const double wrong_error = edge_error(out, g, m).chroma;
    std::printf("[ figures  ] left-sited chroma warped as centre-sited: chroma edge error %.3f px\n", wrong_error);
    EXPECT_GT(wrong_error, 0.25);
}

TEST(Planar, BordersAreBlackInTheFramesRangeOrReplicated) {
    const int w = 64, h = 48;
    const Similarity shift = Similarity::from_params(1.0, 0.0, 20, 0);  // uncovers the left 20 columns
    for (const bool full : {false, true})
        for (const int bits : {8, 10}) {
            const auto g = yuv_planes(1, 1, ChromaSiting::Left, full, bits);
            std::vector<cv::Mat> in(3), out(3);
            for (int i = 0; i < 3; ++i) {
                in[i] = cv::Mat(plane_size(w, h, g[i]), bits == 8 ? CV_8U : CV_16U, cv::Scalar(bits == 8 ? 200 : 800));
                out[i].create(in[i].size(), in[i].type());
            }
            Compensator(one_frame(shift), make_border_filler("black"), w, h, cv::INTER_LINEAR)
                .render_planes(in, out, {g.begin(), g.end()}, 0);
            const double k = bits == 8 ? 1 : 4;
            EXPECT_EQ(cv::mean(out[0](cv::Rect(0, 0, 10, h)))[0], (full ? 0 : 16) * k) << full << " " << bits;
            EXPECT_EQ(cv::mean(out[1](cv::Rect(0, 0, 5, h / 2)))[0], 128 * k);
            EXPECT_EQ(cv::mean(out[2](cv::Rect(0, 0, 5, h / 2)))[0], 128 * k);
            EXPECT_EQ(cv::mean(out[0](cv::Rect(30, 0, 30, h)))[0], 200 * k);  // the picture itself
            Compensator(one_frame(shift), make_border_filler("replicate"), w, h, cv::INTER_LINEAR)
                .render_planes(in, out, {g.begin(), g.end()}, 0);
            EXPECT_EQ(cv::mean(out[0](cv::Rect(0, 0, 10, h)))[0], 200 * k);
        }
}

TEST(Planar, TenBitKeepsItsLowBitsAndRange) {
    const int w = 96, h = 64;
    const auto g = yuv_planes(1, 1, ChromaSiting::Left, false, 10);
    std::vector<cv::Mat> in(3), out(3);
    cv::RNG rng(3);
    for (int i = 0; i < 3; ++i) {
        in[i].create(plane_size(w, h, g[i]), CV_16U);
        rng.fill(in[i], cv::RNG::UNIFORM, 0, 1024);  // noise 0..1023: every low bit, sharp edges
        out[i].create(in[i].size(), CV_16U);
    }
    // Identity: every sample comes back exactly.
    Compensator(one_frame(Similarity::identity()), make_border_filler("black"), w, h, cv::INTER_LINEAR)
        .render_planes(in, out, {g.begin(), g.end()}, 0);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(cv::norm(in[i], out[i], cv::NORM_INF), 0.0) << "plane " << i;
    // Bicubic overshoots on noise; the result stays within 10 bits.
    Compensator(one_frame(Similarity::from_params(1.03, 0.02, 0.4, 0.3)), make_border_filler("replicate"), w, h,
                cv::INTER_CUBIC)
        .render_planes(in, out, {g.begin(), g.end()}, 0);
    for (int i = 0; i < 3; ++i) {
        double lo, hi;
        cv::minMaxLoc(out[i], &lo, &hi);
        EXPECT_LE(hi, 1023.0) << "plane " << i;
    }
}

TEST(Planar, RenderPlanesRejectsWrongPlanes) {
    const auto g = yuv_planes(1, 1, ChromaSiting::Left, false, 8);
    const Compensator comp(one_frame(Similarity::identity()), make_border_filler("black"), 64, 48, cv::INTER_LINEAR);
    std::vector<cv::Mat> in = {cv::Mat(48, 64, CV_8U), cv::Mat(24, 32, CV_8U), cv::Mat(24, 32, CV_8U)}, out = in;
    for (auto& m : out) m = m.clone();
    EXPECT_NO_THROW(comp.render_planes(in, out, {g.begin(), g.end()}, 0));
    EXPECT_THROW(comp.render_planes(in, out, {g.begin(), g.end()}, 1), std::out_of_range);
    std::vector<cv::Mat> small = in;
    small[1] = cv::Mat(23, 32, CV_8U);
    EXPECT_THROW(comp.render_planes(small, out, {g.begin(), g.end()}, 0), std::invalid_argument);
    std::vector<cv::Mat> deep = in;
    deep[0] = cv::Mat(48, 64, CV_16U);
    EXPECT_THROW(comp.render_planes(deep, out, {g.begin(), g.end()}, 0), std::invalid_argument);
}

TEST(Planar, LumaAsGrey) {
    cv::Mat y8 = (cv::Mat_<uint8_t>(1, 4) << 16, 126, 235, 250);
    const cv::Mat g8 = luma_to_grey(y8, false, 8);
    EXPECT_EQ(g8.at<uint8_t>(0), 0);
    EXPECT_EQ(g8.at<uint8_t>(1), 128);  // (126-16)*255/219 = 128.08
    EXPECT_EQ(g8.at<uint8_t>(2), 255);
    EXPECT_EQ(g8.at<uint8_t>(3), 255);  // above the range: clamped
    EXPECT_EQ(luma_to_grey(y8, true, 8).data, y8.data);  // full range 8-bit: the plane itself
    cv::Mat y10 = (cv::Mat_<uint16_t>(1, 4) << 64, 504, 940, 1023);
    const cv::Mat g10 = luma_to_grey(y10, false, 10);
    ASSERT_EQ(g10.type(), CV_8U);
    EXPECT_EQ(g10.at<uint8_t>(0), 0);
    EXPECT_EQ(g10.at<uint8_t>(1), 128);
    EXPECT_EQ(g10.at<uint8_t>(2), 255);
    const cv::Mat f10 = luma_to_grey(y10, true, 10);
    EXPECT_EQ(f10.at<uint8_t>(3), 255);
    EXPECT_EQ(f10.at<uint8_t>(0), 16);  // 64 * 255 / 1023 = 15.95
    EXPECT_THROW(luma_to_grey(y10, false, 8), std::invalid_argument);
}
