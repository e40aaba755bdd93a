// test_aerohost_tracks.cpp — aerohost's moving-object options (--tracks,
// --tracks-coords, --draw-tracks) with the real plugin on a clip made here
// (media::VideoWriter): a textured ground under a shaking camera and two
// vehicles driving over it.
#include <gtest/gtest.h>

#include "aerostab_media/media.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include "file_text.hpp"
#include "textured_world.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kDir = std::string(HOST_TEST_DIR) + "/tracks";

struct Result {
    int code = -1;
    std::string err;
};

Result run(const std::string& args, const std::string& tag) {
    const std::string err = kDir + "/" + tag + ".err";
    const std::string cmd = std::string(AEROHOST_BIN) + " " + args + " >/dev/null 2>" + err;
    const int st = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text(err);
    return r;
}

constexpr int W = 320, H = 240, N = 45;

cv::Point2d shake(int k) { return {40 + 3.0 * std::sin(k * 1.3), 50 + 2.5 * std::cos(k * 1.7)}; }
cv::Rect2d vehicle(int i, int k) {  // world pixels
    return i == 0 ? cv::Rect2d(90 + 2.0 * k, 150, 22, 10) : cv::Rect2d(300, 100 + 1.5 * k, 10, 20);
}

// The clip, once per test process; written under a private name and renamed,
// as ctest may run these tests in parallel processes.
const std::string& clip() {
    static const std::string path = [] {
        fs::create_directories(kDir);
        media::set_log_level(media::LogLevel::Quiet);
        const std::string p = kDir + "/movers.mp4";
        const std::string tmp = kDir + "/.movers-" + std::to_string(getpid()) + ".mp4";
        cv::Mat world = textured_world(360, 480, 11);
        media::WriterOptions wo;
        wo.width = W;
        wo.height = H;
        wo.time_base = {1, 30};
        wo.frame_rate = {30, 1};
        wo.crf = 10;
        wo.preset = "ultrafast";
        media::VideoWriter wr(tmp, wo);
        for (int k = 0; k < N; ++k) {
            cv::Mat w = world.clone();
            for (int i = 0; i < 2; ++i) {
                const cv::Rect2d b = vehicle(i, k);
                const cv::Rect r(cvRound(b.x), cvRound(b.y), cvRound(b.width), cvRound(b.height));
                cv::rectangle(w, r, i ? cv::Scalar(200, 120, 30) : cv::Scalar(235, 235, 235), -1);
                cv::rectangle(w, cv::Rect(r.x + 3, r.y + 2, r.width / 3, r.height - 4), cv::Scalar(20, 20, 20), -1);
            }
            cv::Mat f;
            const cv::Matx23d m(1, 0, -shake(k).x, 0, 1, -shake(k).y);
            cv::warpAffine(w, f, m, cv::Size(W, H), cv::INTER_LINEAR, cv::BORDER_REFLECT);
            wr.write(f.data, static_cast<int>(f.step), k);
        }
        wr.finish();
        fs::rename(tmp, p);
        return p;
    }();
    return path;
}

struct MotLine {
    int frame, id;
    double left, top, w, h, conf;
};

std::vector<MotLine> read_mot(const std::string& path) {
    std::vector<MotLine> out;
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
        MotLine m{};
        double a, b, c;
        EXPECT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &m.frame, &m.id, &m.left, &m.top, &m.w,
                              &m.h, &m.conf, &a, &b, &c),
                  10)
            << line;
        EXPECT_EQ(a, -1);
        EXPECT_EQ(b, -1);
        EXPECT_EQ(c, -1);
        out.push_back(m);
    }
    return out;
}

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
    const double in = (a & b).area();
    return in / (a.area() + b.area() - in);
}

}  // namespace

TEST(AerohostTracks, WritesMotChallengeTracksInInputPixels) {
    const std::string tracks = kDir + "/input.txt";
    const Result r = run("-f " REAL_PLUGIN " " + clip() + " -o " + kDir + "/input.mp4 --tracks " + tracks + " -q", "input");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rows = read_mot(tracks);
    ASSERT_FALSE(rows.empty());
    int hits = 0;
    for (const auto& m : rows) {
        EXPECT_GE(m.frame, 1);
        EXPECT_LE(m.frame, N);
        EXPECT_GE(m.id, 1);
        EXPECT_GE(m.conf, 0);
        EXPECT_LE(m.conf, 1);
        // 1-based MOTChallenge corner: the frame pixel box is left-1, top-1.
        const int k = m.frame - 1;
        const cv::Rect2d box(m.left - 1, m.top - 1, m.w, m.h);
        for (int i = 0; i < 2; ++i) {
            const cv::Rect2d v = vehicle(i, k);
            hits += iou(box, {v.x - shake(k).x, v.y - shake(k).y, v.width, v.height}) >= 0.3;
        }
    }
    EXPECT_GE(hits, 50) << rows.size() << " rows";
    EXPECT_NE(read_text(kDir + "/input.mp4.log").find("\nobject "), std::string::npos);
}

TEST(AerohostTracks, StabilizedCoordinatesAndOverlay) {
    const std::string tracks = kDir + "/stab.txt";
    const Result r = run("-f " REAL_PLUGIN " " + clip() + " -o " + kDir + "/stab.mp4 --tracks " + tracks +
                             " --tracks-coords stabilized --draw-tracks -q",
                         "stab");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rows = read_mot(tracks);
    ASSERT_FALSE(rows.empty());
    // Red boxes in the output where there is no red in the input.
    media::VideoReader out(kDir + "/stab.mp4", media::PixelFormat::BGR24);
    media::Frame f;
    int red = 0, frames = 0;
    while (out.read(f)) {
        ++frames;
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x) {
                const uint8_t* p = f.data.data() + y * f.stride + 3 * x;
                red += p[2] > 180 && p[1] < 70 && p[0] < 70;
            }
    }
    EXPECT_EQ(frames, N);
    EXPECT_GT(red, 500);
}

TEST(AerohostTracks, RefusesWhatCannotWork) {
    // A plugin without get_objects.
    Result r = run("-f " FAKE_PLUGIN " " + clip() + " -o " + kDir + "/fake.mp4 --tracks " + kDir + "/fake.txt -q", "fake");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("does not report moving objects"), std::string::npos) << r.err;
    // Detection switched off explicitly.
    r = run("-f " REAL_PLUGIN " " + clip() + " -o " + kDir + "/none.mp4 -p detect=none --tracks " + kDir + "/none.txt -q",
            "none");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("detect=none"), std::string::npos) << r.err;
    // detect=after has its tracks in pass 2 only.
    r = run("-f " REAL_PLUGIN " " + clip() + " --pass 1 --log " + kDir + "/after.log -p detect=after --tracks " + kDir +
                "/after.txt -q",
            "after");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("pass 2"), std::string::npos) << r.err;
    r = run("-f " REAL_PLUGIN " " + clip() + " --tracks-coords sideways", "coords");
    EXPECT_EQ(r.code, 2);
    EXPECT_FALSE(fs::exists(kDir + "/fake.txt"));
}
