// Moving objects through the C ABI (get_objects, detect=integrated|after,
// draw_tracks), loaded with dlopen like a host does.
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
#include "textured_world.hpp"

namespace {

// A textured ground under a shaking camera, with two vehicles driving over it.
struct MoverClip {
    static constexpr int W = 320, H = 240;
    cv::Mat world;
    int n;
    explicit MoverClip(int frames) : n(frames) {
        world = textured_world(360, 480, 11);
    }
    cv::Point2d shake(int k) const { return {40 + 3.0 * std::sin(k * 1.3), 50 + 2.5 * std::cos(k * 1.7)}; }
    // Vehicle boxes in world pixels (edge convention).
    cv::Rect2d vehicle(int i, int k) const {
        return i == 0 ? cv::Rect2d(90 + 2.0 * k, 150, 22, 10) : cv::Rect2d(300, 100 + 1.5 * k, 10, 20);
    }
    cv::Mat frame(int k) const {
        cv::Mat w = world.clone();
        for (int i = 0; i < 2; ++i) {
            const cv::Rect2d b = vehicle(i, k);
            const cv::Rect r(cvRound(b.x), cvRound(b.y), cvRound(b.width), cvRound(b.height));
            cv::rectangle(w, r, i ? cv::Scalar(30, 30, 220) : cv::Scalar(235, 235, 235), -1);
            cv::rectangle(w, cv::Rect(r.x + 3, r.y + 2, r.width / 3, r.height - 4), cv::Scalar(20, 20, 20), -1);
        }
        const cv::Point2d o = shake(k);
        cv::Mat out;
        const cv::Matx23d m(1, 0, -o.x, 0, 1, -o.y);
        cv::warpAffine(w, out, m, cv::Size(W, H), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        return out;
    }
    cv::Rect2d vehicle_in_frame(int i, int k) const {
        const cv::Rect2d b = vehicle(i, k);
        return {b.x - shake(k).x, b.y - shake(k).y, b.width, b.height};
    }
};

aerostab_frame desc(cv::Mat& m, int64_t index) {
    return aerostab_frame{m.cols, m.rows, static_cast<int32_t>(m.step), AEROSTAB_PIX_BGR24, m.data, index, index / 30.0, {}, {}, 0};
}

std::string temp_path(const char* name) { return std::string(testing::TempDir()) + name; }

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double in = (a & b).area();
    return in / (a.area() + b.area() - in);
}

std::vector<aerostab_object> objects(const aerostab_api* api, aerostab_instance* inst, int64_t k, int32_t coords) {
    size_t n = 0;
    EXPECT_EQ(api->get_objects(inst, k, coords, nullptr, 0, &n), AEROSTAB_OK) << api->last_error(inst);
    std::vector<aerostab_object> v(n);
    if (n) {
        EXPECT_EQ(api->get_objects(inst, k, coords, v.data(), v.size(), &n), AEROSTAB_OK) << api->last_error(inst);
    }
    return v;
}

const aerostab_stream_info kInfo{MoverClip::W, MoverClip::H, AEROSTAB_PIX_BGR24, 30, 1, 50, 0, 0, 0, 0};

void pass1(const aerostab_api* api, aerostab_instance* inst, const MoverClip& clip) {
    ASSERT_EQ(api->begin_analysis(inst, &kInfo), AEROSTAB_OK) << api->last_error(inst);
    size_t n = 0;
    EXPECT_EQ(api->get_objects(inst, 0, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_STATE);
    for (int k = 0; k < clip.n; ++k) {
        cv::Mat f = clip.frame(k);
        aerostab_frame d = desc(f, k);
        ASSERT_EQ(api->analyze_frame(inst, &d), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_analysis(inst), AEROSTAB_OK) << api->last_error(inst);
}

int red_pixels(const cv::Mat& m) {
    int n = 0;
    for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x) {
            const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
            n += p[2] > 200 && p[0] < 60 && p[1] < 60;
        }
    return n;
}

}  // namespace

TEST(PluginObjects, TableHasGetObjects) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    EXPECT_TRUE(AEROSTAB_API_HAS(api, get_objects));
    EXPECT_EQ(api->abi_version, 1u);
}

TEST(PluginObjects, IntegratedTracksInTheLogAndThroughGetObjects) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const MoverClip clip(50);
    const std::string log = temp_path("objects_integrated.log");
    std::remove(log.c_str());
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect", "integrated"), AEROSTAB_OK);
    pass1(api, inst, clip);

    // Both vehicles are found in the later frames, in input-frame pixels.
    int found[2] = {0, 0};
    for (int k = 20; k < clip.n; ++k)
        for (const aerostab_object& o : objects(api, inst, k, AEROSTAB_COORDS_INPUT)) {
            EXPECT_EQ(o.frame, k);
            EXPECT_GE(o.track_id, 1);
            EXPECT_GT(o.w, 0);
            EXPECT_GE(o.confidence, 0);
            EXPECT_LE(o.confidence, 1);
            for (int i = 0; i < 2; ++i) found[i] += iou({o.x, o.y, o.w, o.h}, clip.vehicle_in_frame(i, k)) >= 0.2;
        }
    EXPECT_GE(found[0], 25);
    EXPECT_GE(found[1], 25);

    // Errors: frame outside the clip, unknown coordinates, a buffer too small.
    size_t n = 0;
    EXPECT_EQ(api->get_objects(inst, clip.n, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->get_objects(inst, -1, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->get_objects(inst, 30, 7, nullptr, 0, &n), AEROSTAB_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(api->get_objects(inst, 30, AEROSTAB_COORDS_INPUT, nullptr, 0, nullptr), AEROSTAB_ERR_INVALID_ARGUMENT);
    ASSERT_EQ(api->get_objects(inst, 40, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_OK);
    ASSERT_GE(n, 1u);
    aerostab_object one;
    size_t got = 0;
    if (n > 1) {
        EXPECT_EQ(api->get_objects(inst, 40, AEROSTAB_COORDS_INPUT, &one, 1, &got), AEROSTAB_ERR_BAD_VALUE);
        EXPECT_EQ(got, n);
        EXPECT_NE(std::strstr(api->last_error(inst), "too small"), nullptr);
    }
    api->destroy(inst);

    // The log has the object lines; a fresh instance reads them in pass 2.
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("\nobject 20 "), std::string::npos);
    EXPECT_NE(text.str().find("param detect integrated"), std::string::npos);

    inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "border", "black"), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "draw_tracks", "1"), AEROSTAB_OK);
    ASSERT_EQ(api->begin_render(inst, &kInfo), AEROSTAB_OK) << api->last_error(inst);
    const auto input = objects(api, inst, 40, AEROSTAB_COORDS_INPUT);
    const auto stab = objects(api, inst, 40, AEROSTAB_COORDS_STABILIZED);
    ASSERT_EQ(input.size(), stab.size());
    ASSERT_FALSE(input.empty());
    double moved = 0;
    for (size_t i = 0; i < input.size(); ++i) {
        EXPECT_EQ(input[i].track_id, stab[i].track_id);
        moved = std::max(moved, std::hypot(input[i].x - stab[i].x, input[i].y - stab[i].y));
    }
    EXPECT_GT(moved, 0.3);  // the correction moved them (the camera shakes by 3 px)
    EXPECT_LT(moved, 15.0);
    // Red boxes on the output; nothing red in the clip itself (its vehicles are red
    // only in the blue-ish channel mix: count what the overlay adds).
    cv::Mat f = clip.frame(40), o(MoverClip::H, MoverClip::W, CV_8UC3);
    aerostab_frame di = desc(f, 40), dout = desc(o, 40);
    ASSERT_EQ(api->render_frame(inst, &di, &dout), AEROSTAB_OK) << api->last_error(inst);
    ASSERT_EQ(api->set_param(inst, "draw_tracks", "0"), AEROSTAB_OK);
    cv::Mat plain(MoverClip::H, MoverClip::W, CV_8UC3);
    aerostab_frame dplain = desc(plain, 40);
    ASSERT_EQ(api->render_frame(inst, &di, &dplain), AEROSTAB_OK);
    EXPECT_GT(red_pixels(o), red_pixels(plain) + 30);
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);
    api->destroy(inst);
}

TEST(PluginObjects, NoDetectionNoObjects) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const MoverClip clip(12);
    const std::string log = temp_path("objects_none.log");
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect", "none"), AEROSTAB_OK);
    size_t n = 0;
    EXPECT_EQ(api->get_objects(inst, 0, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_STATE);  // no log yet
    pass1(api, inst, clip);
    EXPECT_EQ(api->get_objects(inst, 0, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_STATE);
    EXPECT_NE(std::strstr(api->last_error(inst), "detect"), nullptr) << api->last_error(inst);
    api->destroy(inst);
}

TEST(PluginObjects, AfterStabilizationModeDetectsInPass2) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const MoverClip clip(50);
    const std::string log = temp_path("objects_after.log");
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect", "after"), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect_registration", "similarity"), AEROSTAB_OK);
    pass1(api, inst, clip);
    size_t n = 0;
    EXPECT_EQ(api->get_objects(inst, 0, AEROSTAB_COORDS_INPUT, nullptr, 0, &n), AEROSTAB_ERR_STATE);
    EXPECT_NE(std::strstr(api->last_error(inst), "pass 2"), nullptr) << api->last_error(inst);
    ASSERT_EQ(api->begin_render(inst, &kInfo), AEROSTAB_OK) << api->last_error(inst);
    for (int k = 0; k < clip.n; ++k) {
        cv::Mat f = clip.frame(k), o(MoverClip::H, MoverClip::W, CV_8UC3);
        aerostab_frame di = desc(f, k), dout = desc(o, k);
        ASSERT_EQ(api->render_frame(inst, &di, &dout), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);
    int found = 0;
    for (int k = 20; k < clip.n; ++k)
        for (const aerostab_object& o : objects(api, inst, k, AEROSTAB_COORDS_INPUT))
            for (int i = 0; i < 2; ++i) found += iou({o.x, o.y, o.w, o.h}, clip.vehicle_in_frame(i, k)) >= 0.2;
    EXPECT_GE(found, 40);
    api->destroy(inst);
}

// Planar frames: the boxes are drawn into Y and chroma alike (red: Cr high),
// at the same places as on BGR frames.
TEST(PluginObjects, PlanarFramesGetTheBoxesInEveryPlane) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const MoverClip clip(50);
    const std::string log = temp_path("objects_planar.log");
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect", "integrated"), AEROSTAB_OK);
    pass1(api, inst, clip);
    api->destroy(inst);

    inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "border", "black"), AEROSTAB_OK);
    const aerostab_stream_info si = planar_test::info(MoverClip::W, MoverClip::H, AEROSTAB_PIX_YUV420P, 50);
    ASSERT_EQ(api->begin_render(inst, &si), AEROSTAB_OK) << api->last_error(inst);
    planar_test::Yuv in = planar_test::to_yuv420(clip.frame(40));
    planar_test::Yuv plain = planar_test::like(in), drawn = planar_test::like(in);
    aerostab_frame di = planar_test::desc(in, 40, 30.0), dp = planar_test::desc(plain, 40, 30.0),
                   dd = planar_test::desc(drawn, 40, 30.0);
    ASSERT_EQ(api->render_frame(inst, &di, &dp), AEROSTAB_OK) << api->last_error(inst);
    ASSERT_EQ(api->set_param(inst, "draw_tracks", "1"), AEROSTAB_OK);
    ASSERT_EQ(api->render_frame(inst, &di, &dd), AEROSTAB_OK) << api->last_error(inst);
    const auto boxes = objects(api, inst, 40, AEROSTAB_COORDS_STABILIZED);
    ASSERT_FALSE(boxes.empty());
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);
    api->destroy(inst);
    // What the overlay changed, per plane, lies on the boxes' outlines (and ids above them).
    for (int i = 0; i < 3; ++i) {
        const int sub = i ? 2 : 1;
        cv::Mat changed = drawn.p[i] != plain.p[i];
        ASSERT_GT(cv::countNonZero(changed), 20) << "plane " << i;
        cv::Mat near = cv::Mat::zeros(changed.size(), CV_8U);
        for (const aerostab_object& b : boxes)
            cv::rectangle(near, cv::Rect(int(b.x / sub) - 3, int(b.y / sub) - 14 / sub, int(b.w / sub) + 7, int(b.h / sub) + 14 / sub + 4),
                          cv::Scalar(255), -1);
        cv::Mat outside = changed & ~near;
        EXPECT_EQ(cv::countNonZero(outside), 0) << "plane " << i;
    }
    // Red: Cr is high on the drawn samples, Y and Cb low.
    cv::Mat cr_red = drawn.p[2] > 200;
    EXPECT_GT(cv::countNonZero(cr_red & (drawn.p[2] != plain.p[2])), 20);
}

// detect=after on planar frames: the detector runs on the rendered Y plane.
TEST(PluginObjects, AfterStabilizationModeOnPlanarFrames) {
    const aerostab_api* api = load();
    ASSERT_NE(api, nullptr);
    const MoverClip clip(50);
    const std::string log = temp_path("objects_after_planar.log");
    aerostab_instance* inst = api->create();
    ASSERT_EQ(api->set_param(inst, "log", log.c_str()), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect", "after"), AEROSTAB_OK);
    ASSERT_EQ(api->set_param(inst, "detect_registration", "similarity"), AEROSTAB_OK);
    pass1(api, inst, clip);
    const aerostab_stream_info si = planar_test::info(MoverClip::W, MoverClip::H, AEROSTAB_PIX_YUV420P, 50);
    ASSERT_EQ(api->begin_render(inst, &si), AEROSTAB_OK) << api->last_error(inst);
    for (int k = 0; k < clip.n; ++k) {
        planar_test::Yuv in = planar_test::to_yuv420(clip.frame(k)), out = planar_test::like(in);
        aerostab_frame di = planar_test::desc(in, k, 30.0), dout = planar_test::desc(out, k, 30.0);
        ASSERT_EQ(api->render_frame(inst, &di, &dout), AEROSTAB_OK) << api->last_error(inst);
    }
    ASSERT_EQ(api->end_render(inst), AEROSTAB_OK);
    int found = 0;
    for (int k = 20; k < clip.n; ++k)
        for (const aerostab_object& o : objects(api, inst, k, AEROSTAB_COORDS_INPUT))
            for (int i = 0; i < 2; ++i) found += iou({o.x, o.y, o.w, o.h}, clip.vehicle_in_frame(i, k)) >= 0.2;
    EXPECT_GE(found, 40);
    api->destroy(inst);
}
