// The parameter registry (plugin/src/param_registry.hpp): one table that
// gives the ABI's parameter list, set/get and the log's settings, with the
// defaults of core's structs; and what a pass-1 log records of it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/analysis_log.hpp"
#include "aerostab_plugin.h"
#include "param_registry.hpp"
#include "plugin_loader.hpp"

using namespace aerostab;

namespace {

std::map<std::string, std::string> as_map(const std::vector<std::pair<std::string, std::string>>& kv) {
    return {kv.begin(), kv.end()};
}

const aerostab_stream_info kInfo{160, 120, AEROSTAB_PIX_BGR24, 25, 1, 6, 0, 0, 0, 0};

// Pass 1 over six views of a random texture into `log`, with `params` set.
void analyse_small_clip(const aerostab_api* api, const std::string& log,
                        const std::vector<std::pair<const char*, const char*>>& params) {
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    for (const auto& [k, v] : params) ASSERT_EQ(api->set_param(inst, k, v), AEROSTAB_OK) << k;
    ASSERT_EQ(api->begin_analysis(inst, &kInfo), AEROSTAB_OK) << api->last_error(inst);
    cv::Mat world(200, 240, CV_8UC3);
    cv::randu(world, 0, 255);
    cv::GaussianBlur(world, world, cv::Size(0, 0), 1.5);
    for (int k = 0; k < kInfo.frame_count; ++k) {
        cv::Mat f = world(cv::Rect(k * 2, k, 160, 120)).clone();
        aerostab_frame d{f.cols, f.rows, static_cast<int32_t>(f.step), AEROSTAB_PIX_BGR24, f.data, k, k / 25.0, {}, {}, 0};
        ASSERT_EQ(api->analyze_frame(inst, &d), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_analysis(inst), AEROSTAB_OK) << api->last_error(inst);
    api->destroy(inst);
}

}  // namespace

// The registry's defaults are the structs' initial values, so the core
// library used alone runs the setup users get from the plugin.
TEST(ParamRegistry, DefaultsAreTheStructsDefaults) {
    const plugin::Settings s;
    const AnalysisParams core;
    const AnalysisParams plugin_side = s.analysis_params();
    EXPECT_TRUE(core.detect_objects);  // the plugin's detect=integrated
    EXPECT_EQ(plugin_side.detect_objects, core.detect_objects);
    EXPECT_EQ(plugin_side.tracking, core.tracking);
    EXPECT_EQ(plugin_side.analysis_width, core.analysis_width);
    EXPECT_EQ(plugin_side.objects.min_stat_samples, core.objects.min_stat_samples);
    EXPECT_EQ(plugin_side.objects.tracker.accel, core.objects.tracker.accel);
    const RenderParams render;
    EXPECT_EQ(s.render.smoothing, render.smoothing);
    EXPECT_EQ(s.render.max_zoom, render.max_zoom);
    for (int i = 0; i < plugin::param_count(); ++i) {
        const aerostab_param_info* p = plugin::param_info(i);
        std::string v;
        ASSERT_TRUE(plugin::get_param(s, p->name, v)) << p->name;
        EXPECT_EQ(v, p->default_value) << p->name;
    }
    // Spot checks against the numbers the structs spell out.
    std::string v;
    plugin::get_param(s, "detect_k", v);
    EXPECT_EQ(v, "4");
    plugin::get_param(s, "contrast", v);
    EXPECT_EQ(v, "0.02");
    plugin::get_param(s, "track_gate", v);
    EXPECT_EQ(v, "13.8");
}

// Every parameter sets its own member: setting one changes exactly one
// setting of the log (or, for pass 2's, the render parameters).
TEST(ParamRegistry, EachNameSetsItsOwnMember) {
    const plugin::Settings base;
    const auto before = as_map(plugin::analysis_settings(base));
    std::set<std::string> names;
    for (int i = 0; i < plugin::param_count(); ++i) {
        const aerostab_param_info* p = plugin::param_info(i);
        EXPECT_TRUE(names.insert(p->name).second) << "twice: " << p->name;
        std::string other;
        char num[64];
        switch (p->type) {
            case AEROSTAB_PARAM_INT:
            case AEROSTAB_PARAM_DOUBLE:
                std::snprintf(num, sizeof num, "%.17g", std::atof(p->default_value) == p->min_value ? p->max_value : p->min_value);
                other = num;
                break;
            case AEROSTAB_PARAM_BOOL: other = std::string(p->default_value) == "1" ? "0" : "1"; break;
            case AEROSTAB_PARAM_ENUM: {
                std::stringstream choices(p->choices);
                while (std::getline(choices, other, '|') && other == p->default_value) {}
                break;
            }
            case AEROSTAB_PARAM_STRING: other = "x.log"; break;
        }
        plugin::Settings s;
        ASSERT_EQ(plugin::set_param(s, p->name, other), "") << p->name << "=" << other;
        std::string back;
        ASSERT_TRUE(plugin::get_param(s, p->name, back));
        EXPECT_NE(back, p->default_value) << p->name;
        const auto after = as_map(plugin::analysis_settings(s));
        int changed = 0;
        for (const auto& [k, val] : after) changed += before.at(k) != val;
        const std::string group = plugin::param_group(i);
        if (before.count(p->name)) {
            EXPECT_EQ(changed, 1) << p->name;
            EXPECT_EQ(after.at(p->name), back) << p->name;
        } else {
            EXPECT_EQ(changed, 0) << p->name << " is not pass 1's but changed its settings";
        }
    }
}

TEST(ParamRegistry, RejectsBadValuesAndKeepsTheOld) {
    plugin::Settings s;
    EXPECT_NE(plugin::set_param(s, "detect_k", "abc"), "");
    EXPECT_NE(plugin::set_param(s, "detect_k", "51"), "");
    EXPECT_NE(plugin::set_param(s, "zoom", "0.5"), "");
    EXPECT_NE(plugin::set_param(s, "border", "fill-it"), "");
    EXPECT_NE(plugin::set_param(s, "smoothing", "1.5"), "");
    EXPECT_NE(plugin::set_param(s, "log", "a\nb"), "");
    EXPECT_NE(plugin::set_param(s, "no_such", "1"), "");
    EXPECT_EQ(as_map(plugin::analysis_settings(s)), as_map(plugin::analysis_settings(plugin::Settings{})));
    EXPECT_EQ(s.render.zoom, 0.0);
    EXPECT_EQ(plugin::set_param(s, "detect_refine", "no"), "");
    EXPECT_FALSE(s.analysis.objects.refine);
    EXPECT_EQ(plugin::set_param(s, "detect", "none"), "");
    EXPECT_FALSE(s.analysis_params().detect_objects);
}

// A few settings are "common" (what --list-params shows by default); every
// other one has a group.
TEST(ParamRegistry, GroupsAndTheCommonFew) {
    std::set<std::string> common;
    for (int i = 0; i < plugin::param_count(); ++i) {
        const char* g = plugin::param_group(i);
        ASSERT_NE(g, nullptr);
        if (std::string(g) == "common") common.insert(plugin::param_info(i)->name);
    }
    for (const char* want : {"smoothness", "zoom", "border", "detect", "log"}) EXPECT_TRUE(common.count(want)) << want;
    EXPECT_LE(common.size(), 12u);
    EXPECT_EQ(plugin::param_group(-1), nullptr);
    EXPECT_EQ(plugin::param_group(plugin::param_count()), nullptr);
}

// Through the ABI: a pass-1 log records every pass-1 setting under its
// parameter name, with the value it ran with.
TEST(ParamRegistry, LogRecordsEverySetting) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    ASSERT_TRUE(AEROSTAB_API_HAS(api, param_group));
    const std::string log = std::string(testing::TempDir()) + "registry.log";
    analyse_small_clip(api, log, {{"detect_min_samples", "20"}, {"track_accel", "0.25"}});
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    const AnalysisLog parsed = parse_log(text.str());
    const auto recorded = as_map(parsed.params);
    plugin::Settings expect;
    plugin::set_param(expect, "detect_min_samples", "20");
    plugin::set_param(expect, "track_accel", "0.25");
    EXPECT_EQ(recorded, as_map(plugin::analysis_settings(expect)));
    EXPECT_EQ(recorded.at("detect_min_samples"), "20");
    EXPECT_EQ(recorded.at("track_accel"), "0.25");
    EXPECT_EQ(recorded.at("detect"), "integrated");
    EXPECT_EQ(recorded.count("smoothing"), 0u);  // pass 2's settings are given at render time
    std::remove(log.c_str());
}

// Logs written before the registry said "param objects integrated" (and
// obj_* names): pass 2 still finds their tracks; a log without either has none.
TEST(ParamRegistry, OldLogsKeepTheirTracks) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const std::string log = std::string(testing::TempDir()) + "registry_old.log";
    analyse_small_clip(api, log, {});
    std::stringstream text;
    text << std::ifstream(log).rdbuf();
    auto render_objects = [&](const std::string& body) {
        std::ofstream(log, std::ios::trunc) << body;
        aerostab_instance* r = api->create();
        api->set_param(r, "log", log.c_str());
        EXPECT_EQ(api->begin_render(r, &kInfo), AEROSTAB_OK) << api->last_error(r);
        size_t count = 0;
        const aerostab_status s = api->get_objects(r, 0, AEROSTAB_COORDS_INPUT, nullptr, 0, &count);
        api->destroy(r);
        return s;
    };
    const std::string now = text.str();
    ASSERT_NE(now.find("param detect integrated\n"), std::string::npos);
    std::string old = now;
    old.replace(old.find("param detect integrated\n"), 24, "param objects integrated\nparam obj_k 4\n");
    EXPECT_EQ(render_objects(old), AEROSTAB_OK);
    std::string none = now;
    none.replace(none.find("param detect integrated\n"), 24, "");
    EXPECT_EQ(render_objects(none), AEROSTAB_ERR_STATE);
    std::remove(log.c_str());
}
