// The log fields pass 2 checks a clip against (frame fingerprints, how the
// times count), find_frame, log comments and sized structs, through the ABI
// as a host calls them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab_plugin.h"
#include "planar_frames.hpp"
#include "plugin_loader.hpp"
#include "file_text.hpp"

namespace {

constexpr int W = 160, H = 120, N = 12;

// Frames of a textured world through a shaking camera; `seed` picks the world.
cv::Mat world_frame(int seed, int k) {
    cv::Mat world(H + 40, W + 40, CV_8UC3);
    cv::RNG rng(seed);
    rng.fill(world, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(world, world, cv::Size(0, 0), 2.0);
    for (int i = 0; i < 40; ++i) {
        // One draw per declarator, in gcc's order of the former cv::circle
        // arguments (textured_world.hpp): call arguments are unsequenced.
        const int c2 = rng.uniform(0, 255), c1 = rng.uniform(0, 255), c0 = rng.uniform(0, 255);
        const int radius = rng.uniform(3, 12);
        const int x = rng.uniform(0, W + 40), y = rng.uniform(0, H + 40);
        cv::circle(world, {x, y}, radius, cv::Scalar(c0, c1, c2), -1);
    }
    // Other worlds are darker too: blurred noise alone has the same block means everywhere.
    if (seed != 1) world.convertTo(world, -1, 0.5, 10.0 * seed);
    cv::Mat out;
    const cv::Matx23d m(1, 0, -20 + 3.0 * std::sin(k * 1.9), 0, 1, -20 + 2.0 * std::cos(k * 2.3));
    cv::warpAffine(world, out, m, cv::Size(W, H), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
}

// A frame and a stream as a host built against this header describes them.
aerostab_frame sized_frame(const cv::Mat& m, int64_t index, double time) {
    return aerostab_frame{m.cols, m.rows, static_cast<int32_t>(m.step), AEROSTAB_PIX_BGR24, m.data, index, time, {}, {},
                          sizeof(aerostab_frame)};
}

aerostab_stream_info sized_info(int32_t times) {
    aerostab_stream_info si = planar_test::info(W, H, AEROSTAB_PIX_BGR24, -1);
    si.struct_size = sizeof si;
    si.times = times;
    return si;
}

struct Session {
    const aerostab_api* api = load();
    aerostab_instance* inst = nullptr;
    explicit Session(const std::string& log) {
        inst = api->create();
        EXPECT_EQ(api->set_host_flags(inst, AEROSTAB_HOST_SIZED_STRUCTS), AEROSTAB_OK);
        EXPECT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    }
    ~Session() { api->destroy(inst); }
    std::string error() const { return api->last_error(inst); }
    std::string value(const char* name) const {
        char buf[64] = "";
        return api->get_param(inst, name, buf, sizeof buf) == AEROSTAB_OK ? buf : "(failed)";
    }
};

// Pass 1 over world `seed` with times 40 * k (a host's milliseconds), comments added.
std::string analyse(const std::string& name, int seed, int32_t times = AEROSTAB_TIMES_HOST) {
    const std::string log = std::string(testing::TempDir()) + name;
    Session s(log);
    const aerostab_stream_info si = sized_info(times);
    EXPECT_EQ(s.api->add_log_comment(s.inst, "too early"), AEROSTAB_ERR_STATE);
    EXPECT_EQ(s.api->begin_analysis(s.inst, &si), AEROSTAB_OK) << s.error();
    for (int k = 0; k < N; ++k) {
        const cv::Mat f = world_frame(seed, k);
        const aerostab_frame d = sized_frame(f, k, times == AEROSTAB_TIMES_HOST ? 40.0 * k : k);
        EXPECT_EQ(s.api->analyze_frame(s.inst, &d), AEROSTAB_OK) << s.error();
    }
    EXPECT_EQ(s.api->add_log_comment(s.inst, "two\nlines"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_EQ(s.api->add_log_comment(s.inst, "host: fed by the test"), AEROSTAB_OK);
    EXPECT_EQ(s.api->end_analysis(s.inst), AEROSTAB_OK) << s.error();
    return log;
}

// Renders frames `ks` of world `seed` from `log`; the statuses.
std::vector<aerostab_status> render(const std::string& log, int seed, const std::vector<int>& ks,
                                    std::vector<std::string>* errors = nullptr) {
    Session s(log);
    const aerostab_stream_info si = sized_info(AEROSTAB_TIMES_HOST);
    EXPECT_EQ(s.api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
    std::vector<aerostab_status> st;
    for (int k : ks) {
        const cv::Mat f = world_frame(seed, k);
        cv::Mat o(H, W, CV_8UC3, cv::Scalar(1, 2, 3));
        const aerostab_frame in = sized_frame(f, k, 40.0 * k);
        aerostab_frame out = sized_frame(o, k, 40.0 * k);
        st.push_back(s.api->render_frame(s.inst, &in, &out));
        if (st.back() != AEROSTAB_OK) {
            EXPECT_EQ(cv::norm(f, o, cv::NORM_INF), 0.0) << "a refused frame passes through unchanged";
            if (errors) errors->push_back(s.error());
        }
    }
    return st;
}

}  // namespace

TEST(PluginStaleLog, PassOneRecordsTimesFingerprintsAndComments) {
    ASSERT_NE(load(), nullptr);
    const std::string text = read_text(analyse("stale_fields.log", 1));
    EXPECT_NE(text.find("\nframes 12\ntimes host\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nframe 3 120 "), std::string::npos) << "the host's time in the time column";
    EXPECT_NE(text.find("\n# host: fed by the test\nfingerprints 8x6 rgb\n"), std::string::npos) << text;
    for (int k = 0; k < N; ++k) EXPECT_NE(text.find("\nfingerprint " + std::to_string(k) + " "), std::string::npos) << k;
    EXPECT_NE(read_text(analyse("stale_counted.log", 1, AEROSTAB_TIMES_COUNTED)).find("\ntimes counted\n"),
              std::string::npos);
}

TEST(PluginStaleLog, TheSameClipRendersAnotherIsRefused) {
    ASSERT_NE(load(), nullptr);
    const std::string log = analyse("stale_a.log", 1);
    for (aerostab_status s : render(log, 1, {0, 1, 5, 11})) EXPECT_EQ(s, AEROSTAB_OK);

    // Another clip: refused at its first frame, and so every frame after it.
    std::vector<std::string> errors;
    const auto st = render(log, 2, {0, 1, 2}, &errors);
    for (aerostab_status s : st) EXPECT_EQ(s, AEROSTAB_ERR_WRONG_FRAME);
    ASSERT_EQ(errors.size(), 3u);
    EXPECT_NE(errors[0].find("the frame at time 0 does not look like frame 0 analysed in pass 1 (difference "),
              std::string::npos)
        << errors[0];
    EXPECT_NE(errors[0].find("levels): the log is from another clip, or the clip's start changed; run pass 1 again"),
              std::string::npos)
        << errors[0];
    EXPECT_EQ(errors[2], errors[0]);
}

TEST(PluginStaleLog, AfterAMatchOnlyTheFrameThatDiffersFails) {
    ASSERT_NE(load(), nullptr);
    const std::string log = analyse("stale_b.log", 1);
    Session s(log);
    const aerostab_stream_info si = sized_info(AEROSTAB_TIMES_HOST);
    ASSERT_EQ(s.api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
    EXPECT_EQ(s.value("log_fingerprints"), "1");
    EXPECT_EQ(s.value("log_times"), "host");
    cv::Mat o(H, W, CV_8UC3);
    const cv::Mat good = world_frame(1, 0), bad = world_frame(2, 1), next = world_frame(1, 2);
    aerostab_frame out = sized_frame(o, 0, 0);
    aerostab_frame in = sized_frame(good, 0, 0);
    EXPECT_EQ(s.api->render_frame(s.inst, &in, &out), AEROSTAB_OK) << s.error();
    in = sized_frame(bad, 1, 40);
    out.index = 1;
    EXPECT_EQ(s.api->render_frame(s.inst, &in, &out), AEROSTAB_ERR_WRONG_FRAME);
    EXPECT_EQ(s.error().find("the log is from another clip"), std::string::npos) << "one frame, not the clip";
    in = sized_frame(next, 2, 80);
    out.index = 2;
    EXPECT_EQ(s.api->render_frame(s.inst, &in, &out), AEROSTAB_OK) << s.error();
}

TEST(PluginStaleLog, OldLogsWithoutTheFieldsRenderUnchecked) {
    ASSERT_NE(load(), nullptr);
    std::istringstream lines(read_text(analyse("stale_c.log", 1)));
    const std::string old_log = std::string(testing::TempDir()) + "stale_old.log";
    {
        std::ofstream out(old_log, std::ios::binary);
        for (std::string line; std::getline(lines, line);)
            if (line.rfind("fingerprint", 0) != 0 && line.rfind("times ", 0) != 0) out << line << "\n";
    }
    for (aerostab_status s : render(old_log, 2, {0, 1})) EXPECT_EQ(s, AEROSTAB_OK) << "no fingerprints: no check";
    Session s(old_log);
    const aerostab_stream_info si = sized_info(AEROSTAB_TIMES_HOST);
    ASSERT_EQ(s.api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
    EXPECT_EQ(s.value("log_fingerprints"), "0");
    EXPECT_EQ(s.value("log_times"), "unknown");
}

TEST(PluginStaleLog, FindFrameByTime) {
    ASSERT_NE(load(), nullptr);
    const std::string log = analyse("stale_d.log", 1);
    Session s(log);
    int64_t index = -7;
    EXPECT_EQ(s.api->find_frame(s.inst, 0.0, &index), AEROSTAB_ERR_STATE);
    EXPECT_EQ(s.value("log_times"), "(failed)") << "known after begin_render";
    const aerostab_stream_info si = sized_info(AEROSTAB_TIMES_HOST);
    ASSERT_EQ(s.api->begin_render(s.inst, &si), AEROSTAB_OK) << s.error();
    for (const auto& [time, want] : std::vector<std::pair<double, int64_t>>{
             {0.0, 0}, {40.0, 1}, {59.0, 1}, {61.0, 2}, {-19.0, 0}, {440.0, 11}, {459.0, 11}}) {
        ASSERT_EQ(s.api->find_frame(s.inst, time, &index), AEROSTAB_OK) << time << ": " << s.error();
        EXPECT_EQ(index, want) << time;
    }
    EXPECT_EQ(s.api->find_frame(s.inst, -21.0, &index), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(s.error().find("time -21 is outside the log's frames (12 frames, times 0..440)"), std::string::npos)
        << s.error();
    EXPECT_EQ(s.api->find_frame(s.inst, 461.0, &index), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(s.api->find_frame(s.inst, NAN, &index), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(s.api->find_frame(s.inst, 0.0, nullptr), AEROSTAB_ERR_INVALID_ARGUMENT);

    // Times that do not increase cannot be searched.
    std::string text = read_text(log);
    const size_t p = text.find("\nframe 2 80 ");
    ASSERT_NE(p, std::string::npos);
    text.replace(p, 12, "\nframe 2 40 ");
    const std::string bad = log + ".same-times";
    std::ofstream(bad, std::ios::binary) << text;
    Session b(bad);
    ASSERT_EQ(b.api->begin_render(b.inst, &si), AEROSTAB_OK) << b.error();
    EXPECT_EQ(b.api->find_frame(b.inst, 40.0, &index), AEROSTAB_ERR_LOG);
    EXPECT_NE(b.error().find("frame times are not increasing at frame 2"), std::string::npos) << b.error();
}

TEST(PluginStaleLog, SizedStructsAndHostFlags) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    aerostab_instance* inst = api->create();
    EXPECT_EQ(api->set_host_flags(inst, 2u), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_EQ(api->set_host_flags(nullptr, AEROSTAB_HOST_SIZED_STRUCTS), AEROSTAB_ERR_INVALID_ARGUMENT);
    ASSERT_EQ(api->set_host_flags(inst, AEROSTAB_HOST_SIZED_STRUCTS), AEROSTAB_OK);
    const std::string log = std::string(testing::TempDir()) + "stale_sized.log";
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    aerostab_stream_info si = sized_info(AEROSTAB_TIMES_HOST);
    si.struct_size = 8;  // a sized host must at least reach its struct_size
    EXPECT_EQ(api->begin_analysis(inst, &si), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(api->last_error(inst)).find("struct_size 8"), std::string::npos) << api->last_error(inst);
    si = sized_info(7);
    EXPECT_EQ(api->begin_analysis(inst, &si), AEROSTAB_ERR_INVALID_ARGUMENT) << "unknown times";
    // A host that stops at struct_size: times (after it) defaults to the host's.
    si = sized_info(AEROSTAB_TIMES_COUNTED);
    si.struct_size = offsetof(aerostab_stream_info, times);
    ASSERT_EQ(api->begin_analysis(inst, &si), AEROSTAB_OK) << api->last_error(inst);
    const cv::Mat f = world_frame(1, 0);
    aerostab_frame d = sized_frame(f, 0, 0);
    d.struct_size = 4;
    EXPECT_EQ(api->analyze_frame(inst, &d), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->set_host_flags(inst, 0), AEROSTAB_ERR_STATE) << "not during a pass";
    for (int k = 0; k < 3; ++k) {
        const cv::Mat g = world_frame(1, k);
        d = sized_frame(g, k, k);
        ASSERT_EQ(api->analyze_frame(inst, &d), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_analysis(inst), AEROSTAB_OK) << api->last_error(inst);
    EXPECT_NE(read_text(log).find("\ntimes host\n"), std::string::npos);
    api->destroy(inst);
}
