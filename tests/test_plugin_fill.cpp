// border=fill through the ABI: the queued render (render_push/render_pull)
// gives every frame back once, in order, with its timestamp; the validity
// mask says what each pixel is; the filled border shows the world; the
// one-in/one-out render_frame fills from earlier frames only; bad settings
// fail with a clear error. The clip: a textured world filmed along a known
// shaky path (translations only, so an output frame's place in the world is
// found by template matching).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "aerostab_plugin.h"
#include "filmed_world.hpp"
#include "planar_frames.hpp"
#include "plugin_loader.hpp"
#include "textured_world.hpp"

namespace {

constexpr int W = 320, H = 240, N = 30;

const FilmedWorld& clip() {
    static const FilmedWorld w = [] {
        FilmedWorld f;
        f.world = textured_world(H + 120, W + 120, 11);
        f.frame = cv::Size(W, H);
        f.origin = {60, 60};
        f.views = shaky_views(N, 9.0, 0.0);
        return f;
    }();
    return w;
}

const cv::Mat& frame(int k) {
    static std::vector<cv::Mat> frames;
    if (frames.empty())
        for (int j = 0; j < N; ++j) frames.push_back(clip().film(clip().world, static_cast<size_t>(j)));
    return frames[static_cast<size_t>(k)];
}

aerostab_frame abi_frame(const cv::Mat& m, int64_t index) {
    return aerostab_frame{m.cols, m.rows, static_cast<int32_t>(m.step), AEROSTAB_PIX_BGR24, m.data, index,
                          0.04 * static_cast<double>(index), {}, {}, sizeof(aerostab_frame)};
}

struct Session {
    const aerostab_api* api = load();
    aerostab_instance* inst = nullptr;
    Session() {
        inst = api->create();
        EXPECT_EQ(api->set_host_flags(inst, AEROSTAB_HOST_SIZED_STRUCTS), AEROSTAB_OK);
    }
    ~Session() { api->destroy(inst); }
    std::string error() const { return api->last_error(inst); }
    aerostab_status set(const char* name, const char* value) { return api->set_param(inst, name, value); }
    aerostab_stream_info info() const {
        aerostab_stream_info si = planar_test::info(W, H, AEROSTAB_PIX_BGR24, N);
        si.struct_size = sizeof si;
        return si;
    }
};

// Pass 1 over the clip (no detection: nothing moves), once per test binary.
const std::string& log_path() {
    static const std::string log = [] {
        const std::string path = std::string(testing::TempDir()) + "aerostab_fill.log";
        Session s;
        EXPECT_EQ(s.set("log", path.c_str()), AEROSTAB_OK);
        EXPECT_EQ(s.set("detect", "none"), AEROSTAB_OK);
        const aerostab_stream_info si = s.info();
        EXPECT_EQ(s.api->begin_analysis(s.inst, &si), AEROSTAB_OK) << s.error();
        for (int k = 0; k < N; ++k) {
            const aerostab_frame f = abi_frame(frame(k), k);
            EXPECT_EQ(s.api->analyze_frame(s.inst, &f), AEROSTAB_OK) << s.error();
        }
        EXPECT_EQ(s.api->end_analysis(s.inst), AEROSTAB_OK) << s.error();
        return path;
    }();
    return log;
}

// A session in pass 2 with `border` at zoom 1. The Gaussian smoother keeps
// the output a pure translation of the world, which error_against_world
// assumes (the l1 path may add a sub-pixel rotation inside its crop room).
void begin_render(Session& s, const char* border, const char* window = "5") {
    ASSERT_EQ(s.set("log", log_path().c_str()), AEROSTAB_OK);
    ASSERT_EQ(s.set("smoother", "gaussian"), AEROSTAB_OK);
    ASSERT_EQ(s.set("border", border), AEROSTAB_OK) << s.error();
    ASSERT_EQ(s.set("zoom", "1"), AEROSTAB_OK);
    ASSERT_EQ(s.set("fill_window", window), AEROSTAB_OK);
    const aerostab_stream_info si = s.info();
    ASSERT_EQ(s.api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
}

cv::Mat mask_of(Session& s, int64_t k) {
    cv::Mat m(H, W, CV_8U, cv::Scalar(9));
    EXPECT_EQ(s.api->render_mask(s.inst, k, m.data, static_cast<int32_t>(m.step)), AEROSTAB_OK) << s.error();
    return m;
}

// Mean absolute error of `out` against the world over `where`: the output's
// place in the world is found from its own picture (template matching of its
// centre, refined to a fraction of a pixel), as the path is a translation.
double error_against_world(const cv::Mat& out, const cv::Mat& where) {
    const cv::Mat& world = clip().world;
    const cv::Rect centre(W / 4, H / 4, W / 2, H / 2);
    cv::Mat score;
    cv::matchTemplate(world, out(centre), score, cv::TM_SQDIFF);
    cv::Point best;
    cv::minMaxLoc(score, nullptr, nullptr, &best, nullptr);
    const auto refine = [&](int x, int y, bool horizontal) {
        const int dx = horizontal, dy = !horizontal;
        if (x - dx < 0 || y - dy < 0 || x + dx >= score.cols || y + dy >= score.rows) return 0.0;
        const double a = score.at<float>(y - dy, x - dx), b = score.at<float>(y, x), c = score.at<float>(y + dy, x + dx);
        const double d = a - 2 * b + c;
        return d > 0 ? 0.5 * (a - c) / d : 0.0;
    };
    const double ox = best.x + refine(best.x, best.y, true) - centre.x, oy = best.y + refine(best.x, best.y, false) - centre.y;
    cv::Mat truth;
    cv::warpAffine(world, truth, cv::Matx23d(1, 0, -ox, 0, 1, -oy), out.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::Mat d;
    cv::absdiff(out, truth, d);
    const cv::Scalar m = cv::mean(d, where);
    return (m[0] + m[1] + m[2]) / 3.0;
}

}  // namespace

TEST(PluginFill, QueuedRenderGivesEveryFrameOnceInOrder) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    ASSERT_TRUE(AEROSTAB_API_HAS(api, render_push) && AEROSTAB_API_HAS(api, render_pull) &&
                AEROSTAB_API_HAS(api, render_mask));
    Session s;
    begin_render(s, "fill");
    char delay[16] = "";
    ASSERT_EQ(api->get_param(s.inst, "render_delay", delay, sizeof delay), AEROSTAB_OK);
    EXPECT_STREQ(delay, "5");
    std::vector<int64_t> order;
    std::vector<double> times;
    int filled_frames = 0;
    double worst_fill = 0, worst_own = 0;
    const auto check_output = [&](const cv::Mat& out, const aerostab_frame& o) {
        order.push_back(o.index);
        times.push_back(o.timestamp);
        const cv::Mat m = mask_of(s, o.index);
        EXPECT_EQ(cv::countNonZero(m > AEROSTAB_MASK_CURRENT), 0) << "mask values are 0, 1 or 2";
        const int filled = cv::countNonZero(m == AEROSTAB_MASK_FILLED);
        if (filled < 200) return;
        ++filled_frames;
        cv::Mat own;
        cv::erode(m == AEROSTAB_MASK_CURRENT, own, cv::Mat(), cv::Point(-1, -1), 2);
        worst_fill = std::max(worst_fill, error_against_world(out, m == AEROSTAB_MASK_FILLED));
        worst_own = std::max(worst_own, error_against_world(out, own));
    };
    cv::Mat out(H, W, CV_8UC3);
    for (int k = 0; k < N; ++k) {
        const aerostab_frame in = abi_frame(frame(k), k);
        aerostab_frame o = abi_frame(out, -1);
        int32_t produced = -1;
        ASSERT_EQ(api->render_push(s.inst, &in, &o, &produced), AEROSTAB_OK) << s.error();
        EXPECT_EQ(produced, k >= 5 ? 1 : 0) << "frame " << k;
        if (produced) check_output(out, o);
    }
    for (;;) {
        aerostab_frame o = abi_frame(out, -1);
        int32_t produced = -1;
        ASSERT_EQ(api->render_pull(s.inst, &o, &produced), AEROSTAB_OK) << s.error();
        if (!produced) break;
        check_output(out, o);
    }
    ASSERT_EQ(order.size(), size_t(N));
    for (int k = 0; k < N; ++k) {
        EXPECT_EQ(order[size_t(k)], k);
        EXPECT_DOUBLE_EQ(times[size_t(k)], 0.04 * k);
    }
    std::printf("[ figures  ] %d frames with a filled border; worst mean error: filled %.2f, own %.2f levels\n",
                filled_frames, worst_fill, worst_own);
    EXPECT_GT(filled_frames, N / 2);
    EXPECT_LT(worst_fill, 6.0);
    EXPECT_LT(worst_own, 4.0);
    // Out of order, or the other render call, in the same pass.
    const aerostab_frame again = abi_frame(frame(3), 3);
    aerostab_frame o = abi_frame(out, -1);
    int32_t produced = 0;
    EXPECT_EQ(api->render_push(s.inst, &again, &o, &produced), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(s.error().find("in order"), std::string::npos) << s.error();
    EXPECT_EQ(api->render_frame(s.inst, &again, &o), AEROSTAB_ERR_STATE);
    EXPECT_EQ(api->end_render(s.inst), AEROSTAB_OK);
}

TEST(PluginFill, RenderFrameFillsFromEarlierFramesOnly) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    Session s;
    begin_render(s, "fill");
    cv::Mat out(H, W, CV_8UC3);
    std::vector<int> filled;
    for (int k = 0; k < N; ++k) {
        const aerostab_frame in = abi_frame(frame(k), k);
        aerostab_frame o = abi_frame(out, k);
        ASSERT_EQ(api->render_frame(s.inst, &in, &o), AEROSTAB_OK) << s.error();
        const cv::Mat m = mask_of(s, k);
        filled.push_back(cv::countNonZero(m == AEROSTAB_MASK_FILLED));
        if (k == 0) {
            EXPECT_GT(cv::countNonZero(m == AEROSTAB_MASK_EMPTY), 200) << "frame 0 has no earlier frame";
        }
    }
    EXPECT_EQ(filled[0], 0);
    int later = 0;
    for (int k = 1; k < N; ++k) later += filled[size_t(k)] > 0;
    EXPECT_GT(later, N / 2);
    cv::Mat m(H, W, CV_8U);
    EXPECT_EQ(api->render_mask(s.inst, 3, m.data, W), AEROSTAB_ERR_STATE) << "only the frame rendered last";
    const aerostab_frame in = abi_frame(frame(0), 0);
    aerostab_frame o = abi_frame(out, 0);
    int32_t produced = 0;
    EXPECT_EQ(api->render_push(s.inst, &in, &o, &produced), AEROSTAB_ERR_STATE);
}

TEST(PluginFill, OtherBordersMaskAndNeedNoDelay) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    Session s;
    begin_render(s, "black");
    char delay[16] = "";
    ASSERT_EQ(api->get_param(s.inst, "render_delay", delay, sizeof delay), AEROSTAB_OK);
    EXPECT_STREQ(delay, "0");
    cv::Mat out(H, W, CV_8UC3);
    int empty = 0;
    for (int k = 0; k < N; ++k) {
        const aerostab_frame in = abi_frame(frame(k), k);
        aerostab_frame o = abi_frame(out, -1);
        int32_t produced = 0;
        ASSERT_EQ(api->render_push(s.inst, &in, &o, &produced), AEROSTAB_OK) << s.error();
        ASSERT_EQ(produced, 1);
        EXPECT_EQ(o.index, k);
        const cv::Mat m = mask_of(s, k);
        EXPECT_EQ(cv::countNonZero(m == AEROSTAB_MASK_FILLED), 0);
        EXPECT_EQ(cv::countNonZero(m > AEROSTAB_MASK_CURRENT), 0);
        empty += cv::countNonZero(m == AEROSTAB_MASK_EMPTY);
        // Black where the mask says empty (away from the edge's interpolated pixels).
        cv::Mat grey, inner;
        cv::cvtColor(out, grey, cv::COLOR_BGR2GRAY);
        cv::erode(m == AEROSTAB_MASK_EMPTY, inner, cv::Mat());
        EXPECT_EQ(cv::countNonZero(grey & inner), 0);
    }
    EXPECT_GT(empty, 1000);
    aerostab_frame o = abi_frame(out, -1);
    int32_t produced = 1;
    EXPECT_EQ(api->render_pull(s.inst, &o, &produced), AEROSTAB_OK);
    EXPECT_EQ(produced, 0);
}

TEST(PluginFill, BadSettingsAreClearErrors) {
    Session s;
    EXPECT_EQ(s.set("fill_window", "-1"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_NE(s.error().find("fill_window"), std::string::npos) << s.error();
    EXPECT_EQ(s.set("fill_window", "61"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_EQ(s.set("fill_fallback", "mirror"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_NE(s.error().find("extrapolate"), std::string::npos) << s.error();
    EXPECT_EQ(s.set("fill_feather", "0"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_EQ(s.set("border", "inpaint"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_NE(s.error().find("fill"), std::string::npos) << s.error();
    EXPECT_EQ(s.set("border", "fill"), AEROSTAB_OK);
    char v[32] = "";
    ASSERT_EQ(s.api->get_param(s.inst, "fill_fallback", v, sizeof v), AEROSTAB_OK);
    EXPECT_STREQ(v, "extrapolate");
    EXPECT_EQ(s.api->get_param(s.inst, "render_delay", v, sizeof v), AEROSTAB_ERR_STATE) << "after begin_render";
    uint8_t m[4];
    EXPECT_EQ(s.api->render_mask(s.inst, 0, m, 4), AEROSTAB_ERR_STATE);
}

TEST(PluginFill, DetectionAfterIgnoresTheFilledBorder) {
    // Nothing moves in the clip: whatever detect=after finds would come from
    // the border (the seams of the fill, or an edge moving with the correction).
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    Session s;
    ASSERT_EQ(s.set("detect", "after"), AEROSTAB_OK);
    begin_render(s, "fill");
    cv::Mat out(H, W, CV_8UC3);
    const auto take = [&](int32_t produced, const aerostab_frame& o) {
        if (produced) {
            EXPECT_GT(cv::countNonZero(mask_of(s, o.index) == AEROSTAB_MASK_CURRENT), 0);
        }
    };
    for (int k = 0; k < N; ++k) {
        const aerostab_frame in = abi_frame(frame(k), k);
        aerostab_frame o = abi_frame(out, -1);
        int32_t produced = 0;
        ASSERT_EQ(api->render_push(s.inst, &in, &o, &produced), AEROSTAB_OK) << s.error();
        take(produced, o);
    }
    for (int32_t produced = 1; produced;) {
        aerostab_frame o = abi_frame(out, -1);
        ASSERT_EQ(api->render_pull(s.inst, &o, &produced), AEROSTAB_OK) << s.error();
        take(produced, o);
    }
    size_t total = 0;
    for (int k = 0; k < N; ++k) {
        size_t count = 0;
        ASSERT_EQ(api->get_objects(s.inst, k, AEROSTAB_COORDS_STABILIZED, nullptr, 0, &count), AEROSTAB_OK) << s.error();
        total += count;
    }
    EXPECT_EQ(total, 0u);
    EXPECT_EQ(api->end_render(s.inst), AEROSTAB_OK);
}
