// Loads aerostab.so with dlopen through its C header only, as a host would.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab_plugin.h"
#include "plugin_loader.hpp"
#include "textured_world.hpp"

namespace {

// A textured world and frames that look at it through a shaking camera.
struct ShakyClip {
    cv::Mat world;
    std::vector<cv::Point2d> offsets;
    ShakyClip(int n) {
        world = textured_world(360, 480, 7);
        for (int k = 0; k < n; ++k) offsets.emplace_back(4.0 * std::sin(k * 1.9), 3.0 * std::cos(k * 2.3));
    }
    cv::Mat frame(int k) const {
        cv::Mat out;
        const cv::Matx23d m(1, 0, offsets[k].x, 0, 1, offsets[k].y);
        cv::warpAffine(world, out, m, cv::Size(320, 240) + cv::Size(0, 0), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        return out(cv::Rect(0, 0, 320, 240)).clone();
    }
};

aerostab_frame desc(cv::Mat& m, int64_t index) {
    return aerostab_frame{m.cols, m.rows, static_cast<int32_t>(m.step), AEROSTAB_PIX_BGR24, m.data, index, index / 25.0, {}, {}, 0};
}

std::string temp_path(const char* name) { return std::string(testing::TempDir()) + name; }

}  // namespace

TEST(PluginAbi, LoadsAndRefusesOtherVersions) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr) << dlerror();
    EXPECT_EQ(api->abi_version, AEROSTAB_ABI_VERSION);
    EXPECT_EQ(api->struct_size, sizeof(aerostab_api));
    void* handle = dlopen(AEROSTAB_PLUGIN_PATH, RTLD_NOW | RTLD_LOCAL);
    auto entry = reinterpret_cast<aerostab_get_api_fn>(dlsym(handle, AEROSTAB_ENTRY_SYMBOL));
    EXPECT_EQ(entry(AEROSTAB_ABI_VERSION + 1), nullptr);
    EXPECT_NE(std::strstr(api->version_string(), "aerostab"), nullptr);
}

TEST(PluginAbi, ParameterTable) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const int n = api->param_count();
    ASSERT_GE(n, 15);
    aerostab_instance* inst = api->create();
    std::vector<std::string> names;
    for (int i = 0; i < n; ++i) {
        aerostab_param_info p;
        ASSERT_EQ(api->param_info(i, &p), AEROSTAB_OK);
        ASSERT_NE(p.name, nullptr);
        ASSERT_NE(p.help, nullptr);
        ASSERT_NE(p.default_value, nullptr);
        EXPECT_GT(std::strlen(p.help), 10u) << p.name;
        names.push_back(p.name);
        // The default is accepted and reads back as itself.
        EXPECT_EQ(api->set_param(inst, p.name, p.default_value), AEROSTAB_OK) << p.name << ": " << api->last_error(inst);
        char buf[256];
        ASSERT_EQ(api->get_param(inst, p.name, buf, sizeof buf), AEROSTAB_OK);
        EXPECT_STREQ(buf, p.default_value);
        if (p.type == AEROSTAB_PARAM_INT || p.type == AEROSTAB_PARAM_DOUBLE) {
            EXPECT_LE(p.min_value, p.max_value);
            char over[64];
            std::snprintf(over, sizeof over, "%g", p.max_value + 1);
            EXPECT_EQ(api->set_param(inst, p.name, over), AEROSTAB_ERR_BAD_VALUE) << p.name;
            EXPECT_NE(std::strstr(api->last_error(inst), "out of range"), nullptr) << api->last_error(inst);
        }
        if (p.type == AEROSTAB_PARAM_ENUM) {
            ASSERT_NE(p.choices, nullptr);
            EXPECT_EQ(api->set_param(inst, p.name, "no-such-choice"), AEROSTAB_ERR_BAD_VALUE);
        }
    }
    for (const char* want : {"log", "analysis_width", "detector", "ratio", "ransac_alpha", "ransac_sigma", "ransac_p",
                             "ransac_max_iter", "smoother", "smoothing", "border", "zoom", "max_zoom"})
        EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
    aerostab_param_info p;
    EXPECT_EQ(api->param_info(n, &p), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->set_param(inst, "bogus", "1"), AEROSTAB_ERR_UNKNOWN_PARAM);
    EXPECT_NE(std::strstr(api->last_error(inst), "bogus"), nullptr);
    EXPECT_EQ(api->set_param(inst, "ratio", "abc"), AEROSTAB_ERR_BAD_VALUE);
    EXPECT_EQ(api->set_param(inst, "zoom", "0.5"), AEROSTAB_ERR_BAD_VALUE);
    api->destroy(inst);
}

TEST(PluginAbi, BothPassesStabilizeSyntheticFrames) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const int n = 40;
    ShakyClip clip(n);
    const std::string log = temp_path("abi_both.log");
    std::remove(log.c_str());

    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "border", "black"), AEROSTAB_OK);
    const aerostab_stream_info info{320, 240, AEROSTAB_PIX_BGR24, 25, 1, n, 0, 0, 0, 0};
    ASSERT_EQ(api->begin_analysis(inst, &info), AEROSTAB_OK) << api->last_error(inst);
    for (int k = 0; k < n; ++k) {
        cv::Mat f = clip.frame(k);
        aerostab_frame d = desc(f, k);
        ASSERT_EQ(api->analyze_frame(inst, &d), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_analysis(inst), AEROSTAB_OK) << api->last_error(inst);
    api->destroy(inst);

    // Pass 2 in a fresh instance: only the log connects the passes.
    inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "border", "black"), AEROSTAB_OK);
    ASSERT_EQ(api->begin_render(inst, &info), AEROSTAB_OK) << api->last_error(inst);
    std::vector<cv::Mat> outs;
    for (int k = 0; k < n; ++k) {
        cv::Mat f = clip.frame(k), o(240, 320, CV_8UC3);
        aerostab_frame in = desc(f, k), out = desc(o, k);
        ASSERT_EQ(api->render_frame(inst, &in, &out), AEROSTAB_OK) << api->last_error(inst);
        outs.push_back(o);
    }
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);
    api->destroy(inst);

    // Frame-to-frame difference in the central region drops well below the input's.
    auto mean_diff = [](const cv::Mat& a, const cv::Mat& b) {
        const cv::Rect c(40, 40, 240, 160);
        cv::Mat d;
        cv::absdiff(a(c), b(c), d);
        return cv::mean(d)[0];
    };
    double in_diff = 0, out_diff = 0;
    for (int k = 1; k < n; ++k) {
        in_diff += mean_diff(clip.frame(k), clip.frame(k - 1));
        out_diff += mean_diff(outs[k], outs[k - 1]);
    }
    EXPECT_LT(out_diff, 0.5 * in_diff) << "input " << in_diff / (n - 1) << " output " << out_diff / (n - 1);
}

TEST(PluginAbi, MisuseGivesErrorsNotCrashes) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    aerostab_instance* inst = api->create();
    const aerostab_stream_info info{64, 48, AEROSTAB_PIX_BGR24, 25, 1, 3, 0, 0, 0, 0};
    cv::Mat f(48, 64, CV_8UC3, cv::Scalar::all(9)), o = f.clone();
    aerostab_frame in = desc(f, 0), out = desc(o, 0);

    EXPECT_EQ(api->set_param(nullptr, "log", "x"), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->set_param(inst, nullptr, "x"), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->begin_analysis(inst, nullptr), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->analyze_frame(inst, &in), AEROSTAB_ERR_STATE);        // before begin
    EXPECT_EQ(api->render_frame(inst, &in, &out), AEROSTAB_ERR_STATE);   // render before analysis
    EXPECT_EQ(api->end_analysis(inst), AEROSTAB_ERR_STATE);
    EXPECT_EQ(api->begin_analysis(inst, &info), AEROSTAB_ERR_INVALID_ARGUMENT);  // no log path
    EXPECT_NE(std::strstr(api->last_error(inst), "log"), nullptr);

    const std::string log = temp_path("abi_misuse.log");
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->begin_analysis(inst, &info), AEROSTAB_OK);
    EXPECT_EQ(api->begin_render(inst, &info), AEROSTAB_ERR_STATE);       // during analysis
    aerostab_frame bad = in;
    bad.width = 32;
    EXPECT_EQ(api->analyze_frame(inst, &bad), AEROSTAB_ERR_INVALID_ARGUMENT);  // wrong size
    bad = in;
    bad.stride = 10;
    EXPECT_EQ(api->analyze_frame(inst, &bad), AEROSTAB_ERR_INVALID_ARGUMENT);  // stride too small
    bad = in;
    bad.data = nullptr;
    EXPECT_EQ(api->analyze_frame(inst, &bad), AEROSTAB_ERR_INVALID_ARGUMENT);
    bad = in;
    bad.index = 5;
    EXPECT_EQ(api->analyze_frame(inst, &bad), AEROSTAB_ERR_INVALID_ARGUMENT);  // out of order
    EXPECT_EQ(api->analyze_frame(inst, nullptr), AEROSTAB_ERR_INVALID_ARGUMENT);
    for (int k = 0; k < 3; ++k) {
        in.index = k;
        ASSERT_EQ(api->analyze_frame(inst, &in), AEROSTAB_OK) << api->last_error(inst);  // textureless: flagged
    }
    ASSERT_EQ(api->end_analysis(inst), AEROSTAB_OK);
    EXPECT_EQ(api->analyze_frame(inst, &in), AEROSTAB_ERR_STATE);        // analyze after end

    // A log for 3 frames against a stream that says 5, or another size.
    aerostab_stream_info other = info;
    other.frame_count = 5;
    EXPECT_EQ(api->begin_render(inst, &other), AEROSTAB_ERR_LOG);
    other = info;
    other.width = 66;
    EXPECT_EQ(api->begin_render(inst, &other), AEROSTAB_ERR_LOG);
    ASSERT_EQ(api->begin_render(inst, &info), AEROSTAB_OK) << api->last_error(inst);
    in.index = 0;
    EXPECT_EQ(api->render_frame(inst, &in, &in), AEROSTAB_ERR_INVALID_ARGUMENT);  // overlapping
    in.index = 3;
    o.setTo(cv::Scalar::all(0));
    EXPECT_EQ(api->render_frame(inst, &in, &out), AEROSTAB_ERR_LOG);    // not in the log...
    EXPECT_EQ(cv::norm(f, o, cv::NORM_INF), 0.0);                       // ...and passed through unchanged
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);

    api->destroy(inst);
    EXPECT_EQ(api->set_param(inst, "log", "x"), AEROSTAB_ERR_INVALID_ARGUMENT);  // after destroy
    EXPECT_NE(std::strstr(api->last_error(nullptr), "destroyed"), nullptr);
    api->destroy(inst);  // double destroy is ignored

    // A missing or damaged log.
    inst = api->create();
    api->set_param(inst, "log", "/nonexistent/dir/x.log");
    EXPECT_EQ(api->begin_render(inst, &info), AEROSTAB_ERR_IO);
    const std::string damaged = temp_path("abi_damaged.log");
    FILE* fp = std::fopen(damaged.c_str(), "w");
    std::fputs("aerostab-log 1\nwidth 64\nheight 48\nfps 25/1\nframes 1\nframe 0 x\n", fp);
    std::fclose(fp);
    api->set_param(inst, "log", damaged.c_str());
    EXPECT_EQ(api->begin_render(inst, &info), AEROSTAB_ERR_LOG);
    EXPECT_NE(std::strstr(api->last_error(inst), "line 6"), nullptr) << api->last_error(inst);
    api->set_param(inst, "log", "/nonexistent/dir/x.log");
    ASSERT_EQ(api->begin_analysis(inst, &info), AEROSTAB_OK);
    in.index = 0;
    ASSERT_EQ(api->analyze_frame(inst, &in), AEROSTAB_OK);
    EXPECT_EQ(api->end_analysis(inst), AEROSTAB_ERR_IO);                 // unwritable log path
    api->destroy(inst);
}

TEST(PluginAbi, TwoInstancesInTwoThreads) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    ShakyClip clip(12);
    std::string logs[2] = {temp_path("abi_t0.log"), temp_path("abi_t1.log")};
    aerostab_status result[2] = {AEROSTAB_ERR_INTERNAL, AEROSTAB_ERR_INTERNAL};
    auto run = [&](int t) {
        aerostab_instance* inst = api->create();
        api->set_param(inst, "log", logs[t].c_str());
        const aerostab_stream_info info{320, 240, AEROSTAB_PIX_BGR24, 25, 1, 12, 0, 0, 0, 0};
        aerostab_status s = api->begin_analysis(inst, &info);
        for (int k = 0; k < 12 && s == AEROSTAB_OK; ++k) {
            cv::Mat f = clip.frame(k);
            aerostab_frame d = desc(f, k);
            s = api->analyze_frame(inst, &d);
        }
        if (s == AEROSTAB_OK) s = api->end_analysis(inst);
        result[t] = s;
        api->destroy(inst);
    };
    std::thread a(run, 0), b(run, 1);
    a.join();
    b.join();
    EXPECT_EQ(result[0], AEROSTAB_OK);
    EXPECT_EQ(result[1], AEROSTAB_OK);
    // Same frames, same settings: the two logs are identical (deterministic analysis).
    auto slurp = [](const std::string& p) {
        std::string s;
        FILE* f = std::fopen(p.c_str(), "rb");
        if (!f) return s;
        char buf[4096];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
        std::fclose(f);
        return s;
    };
    EXPECT_FALSE(slurp(logs[0]).empty());
    EXPECT_EQ(slurp(logs[0]), slurp(logs[1]));
}
