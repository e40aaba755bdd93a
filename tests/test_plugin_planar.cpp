// Planar YUV frames through the C ABI (loaded with dlopen, as a host does):
// the same picture given as BGR24 and as YUV 4:2:0 analyses and renders
// alike, chroma stays on luma after a rotation, 10-bit keeps its bits,
// borders are black in the frame's range, and bad planar frames are errors.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab_plugin.h"
#include "plugin_loader.hpp"
#include "planar_frames.hpp"

using namespace planar_test;

namespace {

std::string temp_path(const char* name) { return std::string(testing::TempDir()) + name; }

constexpr int W = 320, H = 240;

// A smooth textured world seen through a camera that shakes and turns.
struct Clip {
    cv::Mat world;
    explicit Clip(int seed = 5) {
        world.create(400, 520, CV_8UC3);
        cv::RNG rng(seed);
        rng.fill(world, cv::RNG::UNIFORM, 0, 255);
        cv::GaussianBlur(world, world, cv::Size(0, 0), 2.0);
        for (int i = 0; i < 160; ++i) {
            // One draw per declarator, in gcc's order of the former cv::circle
            // arguments (textured_world.hpp): call arguments are unsequenced.
            const int c2 = rng.uniform(0, 255), c1 = rng.uniform(0, 255), c0 = rng.uniform(0, 255);
            const int radius = rng.uniform(3, 15);
            const int x = rng.uniform(0, 520), y = rng.uniform(0, 400);
            cv::circle(world, {x, y}, radius, cv::Scalar(c0, c1, c2), -1);
        }
        cv::GaussianBlur(world, world, cv::Size(0, 0), 1.0);
    }
    cv::Mat frame(int k) const {
        const double a = 0.02 * std::sin(k * 1.1), tx = 100 + 4.0 * std::sin(k * 1.9), ty = 80 + 3.0 * std::cos(k * 2.3);
        const cv::Matx23d m(std::cos(a), -std::sin(a), -tx, std::sin(a), std::cos(a), -ty);
        cv::Mat out;
        cv::warpAffine(world, out, m, cv::Size(W, H), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        return out;
    }
};

aerostab_frame bgr_desc(cv::Mat& m, int64_t index) {
    aerostab_frame f{};
    f.width = m.cols;
    f.height = m.rows;
    f.stride = static_cast<int32_t>(m.step);
    f.pixfmt = AEROSTAB_PIX_BGR24;
    f.data = m.data;
    f.index = index;
    f.timestamp = index / 25.0;
    return f;
}

aerostab_stream_info bgr_info(int64_t n) { return info(W, H, AEROSTAB_PIX_BGR24, n); }  // range, siting: ignored for packed

// A log of n frames at W x H whose frame `at` moves by (angle, tx, ty) and
// the next one back: the corrections there rotate and translate.
std::string write_log(const char* name, int n, int at, double angle, double tx, double ty) {
    const std::string path = temp_path(name);
    std::ofstream f(path);
    f << "aerostab-log 1\nwidth " << W << "\nheight " << H << "\nfps 25/1\nframes " << n << "\n";
    for (int k = 0; k < n; ++k) {
        double a = 0, x = 0, y = 0;
        if (k == at) a = angle, x = tx, y = ty;
        if (k == at + 1) {  // the inverse of the motion at `at`
            const double c = std::cos(-angle), s = std::sin(-angle);
            a = -angle, x = -(c * tx - s * ty), y = -(s * tx + c * ty);
        }
        f << "frame " << k << " " << k / 25.0 << " 1 " << a << " " << x << " " << y << " 100 90 0.9 "
          << (k == 0 ? "first" : "-") << "\n";
    }
    return path;
}

// Motions (angle, tx, ty) of a log's frame lines.
std::vector<cv::Vec3d> motions(const std::string& path) {
    std::ifstream f(path);
    std::vector<cv::Vec3d> r;
    std::string line;
    while (std::getline(f, line)) {
        std::istringstream ss(line);
        std::string tag;
        long long k;
        double t, s, a, x, y;
        if (ss >> tag >> k >> t >> s >> a >> x >> y && tag == "frame") r.emplace_back(a, x, y);
    }
    return r;
}

struct Session {
    const aerostab_api* api;
    aerostab_instance* inst;
    Session(const aerostab_api* a, const std::string& log, std::vector<std::pair<const char*, const char*>> params = {})
        : api(a), inst(a->create()) {
        EXPECT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
        for (const auto& [k, v] : params) EXPECT_EQ(api->set_param(inst, k, v), AEROSTAB_OK) << k;
    }
    ~Session() { api->destroy(inst); }
    const char* error() const { return api->last_error(inst); }
};

double mean_abs(const cv::Mat& a, const cv::Mat& b, const cv::Rect& roi) {
    cv::Mat d;
    cv::absdiff(a(roi), b(roi), d);
    return cv::mean(d)[0];
}

// Where row r of a plane crosses the midpoint between its values at columns
// c0 and c1 (searched between them), in plane pixels.
double crossing(const cv::Mat& plane, int r, int c0, int c1) {
    cv::Mat row;
    plane.row(r).convertTo(row, CV_64F);
    const double mid = 0.5 * (row.at<double>(c0) + row.at<double>(c1));
    for (int c = c0; c < c1; ++c) {
        const double a = row.at<double>(c) - mid, b = row.at<double>(c + 1) - mid;
        if ((a <= 0) != (b <= 0)) return c + a / (a - b);
    }
    return -1;
}

}  // namespace

TEST(PluginPlanar, SupportsThePlanarFormats) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    ASSERT_TRUE(AEROSTAB_API_HAS(api, supports_pixfmt));
    for (int f = AEROSTAB_PIX_BGR24; f <= AEROSTAB_PIX_YUV444P10; ++f) EXPECT_TRUE(api->supports_pixfmt(f)) << f;
    EXPECT_FALSE(api->supports_pixfmt(0));
    EXPECT_FALSE(api->supports_pixfmt(9));
    EXPECT_EQ(api->abi_version, 1u);
}

// Pass 1 on the Y plane finds the motions it finds on BGR, and pass 2 on the
// planes gives what rendering BGR and converting the result gives, plane by
// plane.
TEST(PluginPlanar, Yuv420AnalysesAndRendersLikeBgr) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const int n = 30;
    const Clip clip;
    const std::string log_bgr = temp_path("planar_bgr.log"), log_yuv = temp_path("planar_yuv.log");
    {
        Session s(api, log_bgr);
        const aerostab_stream_info si = bgr_info(n);
        ASSERT_EQ(api->begin_analysis(s.inst, &si), AEROSTAB_OK) << s.error();
        for (int k = 0; k < n; ++k) {
            cv::Mat f = clip.frame(k);
            const aerostab_frame d = bgr_desc(f, k);
            ASSERT_EQ(api->analyze_frame(s.inst, &d), AEROSTAB_OK) << s.error();
        }
        ASSERT_EQ(api->end_analysis(s.inst), AEROSTAB_OK) << s.error();
    }
    {
        Session s(api, log_yuv);
        const aerostab_stream_info si = info(W, H, AEROSTAB_PIX_YUV420P, n);
        ASSERT_EQ(api->begin_analysis(s.inst, &si), AEROSTAB_OK) << s.error();
        for (int k = 0; k < n; ++k) {
            Yuv y = to_yuv420(clip.frame(k));
            const aerostab_frame d = desc(y, k);
            ASSERT_EQ(api->analyze_frame(s.inst, &d), AEROSTAB_OK) << s.error();
        }
        ASSERT_EQ(api->end_analysis(s.inst), AEROSTAB_OK) << s.error();
        char buf[32];
        ASSERT_EQ(api->get_param(s.inst, "log_frames", buf, sizeof buf), AEROSTAB_OK);
        EXPECT_STREQ(buf, "30");
    }
    const auto a = motions(log_bgr), b = motions(log_yuv);
    ASSERT_EQ(a.size(), size_t(n));
    ASSERT_EQ(b.size(), size_t(n));
    double worst = 0;
    for (int k = 1; k < n; ++k) {
        EXPECT_NEAR(a[k][0], b[k][0], 2e-3) << k;
        worst = std::max({worst, std::abs(a[k][1] - b[k][1]), std::abs(a[k][2] - b[k][2])});
    }
    EXPECT_LT(worst, 0.15) << "largest translation difference, px";

    Session s(api, log_bgr, {{"border", "black"}});
    const aerostab_stream_info si_bgr = bgr_info(n), si_yuv = info(W, H, AEROSTAB_PIX_YUV420P, n);
    for (int k : {3, 17, 26}) {
        cv::Mat f = clip.frame(k), o(H, W, CV_8UC3);
        ASSERT_EQ(api->begin_render(s.inst, &si_bgr), AEROSTAB_OK) << s.error();
        aerostab_frame di = bgr_desc(f, k), dout = bgr_desc(o, k);
        ASSERT_EQ(api->render_frame(s.inst, &di, &dout), AEROSTAB_OK) << s.error();
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        const Yuv want = to_yuv420(o);

        ASSERT_EQ(api->begin_render(s.inst, &si_yuv), AEROSTAB_OK) << s.error();
        Yuv in = to_yuv420(f), out = like(in);
        aerostab_frame yi = desc(in, k), yo = desc(out, k);
        ASSERT_EQ(api->render_frame(s.inst, &yi, &yo), AEROSTAB_OK) << s.error();
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        // Inside a margin (the black borders differ: BGR black is Y 16 after conversion too, but its edge is
        // resampled once more).
        EXPECT_LT(mean_abs(want.p[0], out.p[0], {16, 16, W - 32, H - 32}), 1.0) << "Y, frame " << k;
        EXPECT_LT(mean_abs(want.p[1], out.p[1], {8, 8, W / 2 - 16, H / 2 - 16}), 1.5) << "Cb, frame " << k;
        EXPECT_LT(mean_abs(want.p[2], out.p[2], {8, 8, W / 2 - 16, H / 2 - 16}), 1.5) << "Cr, frame " << k;
    }
}

// A sharp colour edge (grey | red) after a correction that rotates and
// translates: the Cr edge is where the Y edge is, and where the BGR path puts it.
TEST(PluginPlanar, ColourEdgeStaysOnTheLumaEdgeAfterRotation) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const std::string log = write_log("planar_rot.log", 9, 4, 0.08, 9.0, -6.0);
    cv::Mat f(H, W, CV_8UC3, cv::Scalar(128, 128, 128));
    f(cv::Rect(W / 2 + 1, 0, W / 2 - 1, H)).setTo(cv::Scalar(0, 0, 255));
    cv::GaussianBlur(f, f, cv::Size(0, 0), 1.2);  // about 3 px wide: 1.5 chroma samples
    for (const int siting : {AEROSTAB_CHROMA_TOPLEFT, AEROSTAB_CHROMA_LEFT, AEROSTAB_CHROMA_CENTER}) {
        Yuv in = to_yuv420(f);
        if (siting != AEROSTAB_CHROMA_TOPLEFT) {
            // Chroma sampled where that siting puts it: between the rows, (and columns).
            const double ox = siting == AEROSTAB_CHROMA_CENTER ? 0.5 : 0.0;
            cv::Mat ycc;
            cv::cvtColor(f, ycc, cv::COLOR_BGR2YCrCb);  // full resolution; only its chroma position matters here
            cv::Mat map_x(H / 2, W / 2, CV_32F), map_y(H / 2, W / 2, CV_32F);
            for (int r = 0; r < H / 2; ++r)
                for (int c = 0; c < W / 2; ++c) {
                    map_x.at<float>(r, c) = float(2 * c + ox);
                    map_y.at<float>(r, c) = float(2 * r + 0.5);
                }
            cv::Mat sampled;
            cv::remap(ycc, sampled, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
            std::vector<cv::Mat> ch;
            cv::split(sampled, ch);
            // I420 chroma is limited range (16..240); YCrCb is full: rescale about 128.
            ch[2].convertTo(in.p[1], CV_8U, 224.0 / 255.0, 128 * (1 - 224.0 / 255.0));
            ch[1].convertTo(in.p[2], CV_8U, 224.0 / 255.0, 128 * (1 - 224.0 / 255.0));
        }
        Session s(api, log, {{"border", "replicate"}, {"smoother", "gaussian"}, {"smoothing", "4"}});
        const aerostab_stream_info si = info(W, H, AEROSTAB_PIX_YUV420P, 9, AEROSTAB_RANGE_LIMITED, siting);
        ASSERT_EQ(api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
        Yuv out = like(in);
        aerostab_frame di = desc(in, 4), dout = desc(out, 4);
        ASSERT_EQ(api->render_frame(s.inst, &di, &dout), AEROSTAB_OK) << s.error();
        // The BGR path on the same frame: its luma edge.
        const aerostab_stream_info sb = bgr_info(9);
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        ASSERT_EQ(api->begin_render(s.inst, &sb), AEROSTAB_OK) << s.error();
        cv::Mat o(H, W, CV_8UC3);
        aerostab_frame bi = bgr_desc(f, 4), bo = bgr_desc(o, 4);
        ASSERT_EQ(api->render_frame(s.inst, &bi, &bo), AEROSTAB_OK) << s.error();
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        cv::Mat grey_bgr = to_yuv420(o).p[0];

        const double ox = siting == AEROSTAB_CHROMA_CENTER ? 0.5 : 0.0, oy = siting == AEROSTAB_CHROMA_TOPLEFT ? 0.0 : 0.5;
        double worst = 0, worst_bgr = 0, x_top = 0, x_bottom = 0;
        for (int r = H / 8; r < 7 * H / 16; ++r) {  // chroma rows in the middle
            const double xc = crossing(out.p[2], r, W / 4 - 40, W / 4 + 40);
            ASSERT_GE(xc, 0) << "row " << r;
            const double yl = 2 * r + oy;  // the luma row this chroma row stands for
            const int r0 = int(std::floor(yl));
            const double t = yl - r0;
            const double xl = (1 - t) * crossing(out.p[0], r0, W / 4, 3 * W / 4) +
                              t * crossing(out.p[0], r0 + 1, W / 4, 3 * W / 4);
            worst = std::max(worst, std::abs(2 * xc + ox - xl));
            worst_bgr = std::max(worst_bgr, std::abs(crossing(grey_bgr, r0, W / 4, 3 * W / 4) - crossing(out.p[0], r0, W / 4, 3 * W / 4)));
            if (r == H / 8) x_top = xl;
            x_bottom = xl;
        }
        std::printf("[ figures  ] siting %d: chroma edge off luma by %.3f px at most, luma off the BGR path's by %.3f px\n",
                    siting, worst, worst_bgr);
        EXPECT_GT(std::abs(x_top - x_bottom), 3.0) << "the correction should rotate the edge";
        EXPECT_LT(worst, 0.3) << "chroma edge off the luma edge (luma px), siting " << siting;
        EXPECT_LT(worst_bgr, 0.15) << "luma edge off the BGR path's, siting " << siting;
    }
}

TEST(PluginPlanar, TenBitKeepsItsBits) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    // No motion at all: the corrections are the identity, every sample comes back.
    const std::string still = write_log("planar_still.log", 5, 2, 0.0, 0.0, 0.0);
    Yuv in;
    in.fmt = AEROSTAB_PIX_YUV420P10;
    cv::RNG rng(9);
    for (int i = 0; i < 3; ++i) {
        in.p[i].create(i ? H / 2 : H, i ? W / 2 : W, CV_16U);
        rng.fill(in.p[i], cv::RNG::UNIFORM, 0, 1024);
    }
    {
        Session s(api, still);
        const aerostab_stream_info si = info(W, H, AEROSTAB_PIX_YUV420P10, 5);
        ASSERT_EQ(api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
        Yuv out = like(in);
        aerostab_frame di = desc(in, 2), dout = desc(out, 2);
        ASSERT_EQ(api->render_frame(s.inst, &di, &dout), AEROSTAB_OK) << s.error();
        for (int i = 0; i < 3; ++i) EXPECT_EQ(cv::norm(in.p[i], out.p[i], cv::NORM_INF), 0.0) << "plane " << i;
    }
    // A real correction: the 10-bit render is the 8-bit one with two more bits.
    const std::string moving = write_log("planar_move10.log", 9, 4, 0.03, 5.5, -3.25);
    const Clip clip;
    Yuv y8 = to_yuv420(clip.frame(4)), y10 = to_10bit(y8);
    Yuv o8 = like(y8), o10 = like(y10);
    for (const char* interp : {"bilinear", "bicubic"}) {
        Session s(api, moving, {{"border", "black"}, {"interpolation", interp}});
        const aerostab_stream_info s8 = info(W, H, AEROSTAB_PIX_YUV420P, 9), s10 = info(W, H, AEROSTAB_PIX_YUV420P10, 9);
        ASSERT_EQ(api->begin_render(s.inst, &s8), AEROSTAB_OK) << s.error();
        aerostab_frame a = desc(y8, 4), b = desc(o8, 4);
        ASSERT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_OK) << s.error();
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        ASSERT_EQ(api->begin_render(s.inst, &s10), AEROSTAB_OK) << s.error();
        a = desc(y10, 4), b = desc(o10, 4);
        ASSERT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_OK) << s.error();
        ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);
        for (int i = 0; i < 3; ++i) {
            cv::Mat scaled;
            o8.p[i].convertTo(scaled, CV_16U, 4.0);
            cv::Mat d;
            cv::absdiff(scaled, o10.p[i], d);
            EXPECT_LT(cv::mean(d)[0], 2.5) << interp << " plane " << i;  // 8-bit rounding is +-2 in 10-bit units
            double lo, hi;
            cv::minMaxLoc(o10.p[i], &lo, &hi);
            EXPECT_LE(hi, 1023.0) << interp << " plane " << i;
            // the output really has 10 bits: not all samples are multiples of 4
            cv::Mat low;
            cv::bitwise_and(o10.p[i], cv::Scalar(3), low);
            EXPECT_GT(cv::countNonZero(low), o10.p[i].total() / 4) << interp << " plane " << i;
        }
    }
}

// Black borders are the range's black: limited Y=16 (64 in 10 bits), full
// Y=0, and Cb=Cr=128 (512).
TEST(PluginPlanar, BlackBordersFollowTheRange) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const std::string log = write_log("planar_border.log", 9, 4, 0.0, 30.0, 0.0);
    for (const int range : {AEROSTAB_RANGE_LIMITED, AEROSTAB_RANGE_FULL})
        for (const bool ten : {false, true}) {
            Yuv in;
            in.fmt = ten ? AEROSTAB_PIX_YUV420P10 : AEROSTAB_PIX_YUV420P;
            const double k = ten ? 4 : 1;
            for (int i = 0; i < 3; ++i)
                in.p[i] = cv::Mat(i ? H / 2 : H, i ? W / 2 : W, ten ? CV_16U : CV_8U, cv::Scalar((i ? 60 : 180) * k));
            Session s(api, log, {{"border", "black"}, {"smoothing", "4"}});
            const aerostab_stream_info si = info(W, H, in.fmt, 9, range);
            ASSERT_EQ(api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
            Yuv out = like(in);
            aerostab_frame di = desc(in, 4), dout = desc(out, 4);
            ASSERT_EQ(api->render_frame(s.inst, &di, &dout), AEROSTAB_OK) << s.error();
            const double y_black = (range == AEROSTAB_RANGE_FULL ? 0 : 16) * k;
            const int y_border = cv::countNonZero(out.p[0] == y_black);
            EXPECT_GT(y_border, 5 * H) << "range " << range << " 10-bit " << ten;  // a strip several columns wide
            EXPECT_GT(cv::countNonZero(out.p[1] == 128 * k), 2 * H / 2) << "range " << range << " 10-bit " << ten;
            EXPECT_GT(cv::countNonZero(out.p[0] == 180 * k), W * H / 2);  // and the picture
        }
}

TEST(PluginPlanar, BadPlanarInputIsAnErrorNotACrash) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const std::string log = write_log("planar_bad.log", 3, 1, 0.0, 1.0, 0.0);
    Session s(api, log);
    aerostab_stream_info si = info(W, H, AEROSTAB_PIX_YUV420P10, 3);
    si.color_range = 7;
    EXPECT_EQ(api->begin_render(s.inst, &si), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(s.error(), "colour range"), nullptr) << s.error();
    si.color_range = AEROSTAB_RANGE_LIMITED;
    si.chroma_siting = 6;
    EXPECT_EQ(api->begin_render(s.inst, &si), AEROSTAB_ERR_INVALID_ARGUMENT);
    si.chroma_siting = AEROSTAB_CHROMA_LEFT;
    si.pixfmt = static_cast<aerostab_pixfmt>(42);
    EXPECT_EQ(api->begin_render(s.inst, &si), AEROSTAB_ERR_INVALID_ARGUMENT);
    si.pixfmt = AEROSTAB_PIX_YUV420P10;
    ASSERT_EQ(api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();

    Yuv in;
    in.fmt = AEROSTAB_PIX_YUV420P10;
    for (int i = 0; i < 3; ++i) in.p[i] = cv::Mat(i ? H / 2 : H, i ? W / 2 : W, CV_16U, cv::Scalar(300));
    Yuv out = like(in);
    aerostab_frame a = desc(in, 1), b = desc(out, 1);
    ASSERT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_OK) << s.error();
    aerostab_frame bad = a;
    bad.planes[1] = nullptr;
    EXPECT_EQ(api->render_frame(s.inst, &bad, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(s.error(), "plane 1 is NULL"), nullptr) << s.error();
    bad = a;
    bad.plane_stride[2] = W / 2;  // bytes: half a row of 16-bit samples
    EXPECT_EQ(api->render_frame(s.inst, &bad, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
    bad = a;
    bad.plane_stride[0] = 2 * W + 1;  // not whole samples
    EXPECT_EQ(api->render_frame(s.inst, &bad, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
    bad = a;
    bad.planes[0] += 1;  // misaligned samples
    EXPECT_EQ(api->render_frame(s.inst, &bad, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
    bad = a;
    bad.pixfmt = AEROSTAB_PIX_YUV420P;  // not the pass's
    EXPECT_EQ(api->render_frame(s.inst, &bad, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
    bad = b;
    bad.planes[2] = a.planes[2];  // output overlaps the input
    EXPECT_EQ(api->render_frame(s.inst, &a, &bad), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(s.error(), "overlap"), nullptr) << s.error();
    a.index = 7;  // not in the log: passed through, and an error
    EXPECT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_ERR_LOG);
    EXPECT_EQ(cv::norm(in.p[1], out.p[1], cv::NORM_INF), 0.0);
    ASSERT_EQ(api->end_render(s.inst), AEROSTAB_OK);

    // Analysis: the same checks, and a packed frame in a planar pass.
    Session p1(api, temp_path("planar_bad_p1.log"));
    aerostab_stream_info s8 = info(W, H, AEROSTAB_PIX_YUV422P, 3);
    ASSERT_EQ(api->begin_analysis(p1.inst, &s8), AEROSTAB_OK) << p1.error();
    cv::Mat bgr(H, W, CV_8UC3, cv::Scalar::all(90));
    aerostab_frame packed = bgr_desc(bgr, 0);
    EXPECT_EQ(api->analyze_frame(p1.inst, &packed), AEROSTAB_ERR_INVALID_ARGUMENT);
    Yuv y422;
    y422.fmt = AEROSTAB_PIX_YUV422P;
    for (int i = 0; i < 3; ++i) y422.p[i] = cv::Mat(H, i ? W / 2 : W, CV_8U, cv::Scalar(100));
    aerostab_frame d = desc(y422, 0);
    d.plane_stride[1] = W / 2 - 1;
    EXPECT_EQ(api->analyze_frame(p1.inst, &d), AEROSTAB_ERR_INVALID_ARGUMENT);
    d = desc(y422, 0);
    EXPECT_EQ(api->analyze_frame(p1.inst, &d), AEROSTAB_OK) << p1.error();
}

// Odd sizes: chroma planes are rounded up, and every sample of them is rendered.
TEST(PluginPlanar, OddSizeChromaIsRoundedUp) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const int w = 65, h = 49;
    const std::string path = temp_path("planar_odd.log");
    {
        std::ofstream f(path);
        f << "aerostab-log 1\nwidth " << w << "\nheight " << h << "\nfps 25/1\nframes 2\n"
          << "frame 0 0 1 0 0 0 0 0 1 first\nframe 1 0.04 1 0 0 0 100 90 0.9 -\n";
    }
    Session s(api, path);
    const aerostab_stream_info si = info(w, h, AEROSTAB_PIX_YUV420P, 2);
    ASSERT_EQ(api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
    Yuv in;
    for (int i = 0; i < 3; ++i) in.p[i] = cv::Mat(i ? 25 : h, i ? 33 : w, CV_8U, cv::Scalar(i ? 77 : 150));
    Yuv out = like(in);
    aerostab_frame a = desc(in, 1), b = desc(out, 1);
    ASSERT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_OK) << s.error();
    for (int i = 0; i < 3; ++i) EXPECT_EQ(cv::norm(in.p[i], out.p[i], cv::NORM_INF), 0.0) << "plane " << i;
    a.plane_stride[1] = 32;  // a row of the rounded-down width is too short
    EXPECT_EQ(api->render_frame(s.inst, &a, &b), AEROSTAB_ERR_INVALID_ARGUMENT);
}
