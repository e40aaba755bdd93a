// test_frei0r_hosts.cpp — the frei0r filter (<build>/frei0r-1/aerostab.so) in
// the real hosts: ffmpeg -vf frei0r, melt (MLT) and gst-launch-1.0
// (frei0r-filter-aerostab). No mocks: every test runs the host binaries on
// clips generated at test time with `aeroeval synth`, and measures results
// with `aeroeval shake` against aerohost's output on the same clip.
//
// ctest runs each TEST as its own process (see CMakeLists.txt); the clips and
// aerohost's reference are made once by Setup.Clips (a ctest fixture) into
// FREI0R_TEST_DIR/shared, each test works in FREI0R_TEST_DIR/<Suite>.<Test>.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>
#include "file_text.hpp"

namespace fs = std::filesystem;

namespace {

// The stated tolerance: a host's residual shake may differ from aerohost's on
// the same clip by at most 10 % or 0.02 px (hosts convert YUV to RGB slightly
// differently, so pass 1 sees slightly different pixels; measured: 1.4-1.8 %
// of 0.36 px on the main clip, 0.017 px of 0.10 on the 208 x 160 one, see
// docs/frei0r.md), and must be at most half the input's.
constexpr double kShakeTolerance = 0.10;
constexpr double kShakeFloor = 0.02;  // px

constexpr int kW = 320, kH = 240, kFrames = 90;           // main clip: ffmpeg keeps frame times at this width
constexpr int kOddW = 208, kOddH = 160, kOddFrames = 45;  // a width where ffmpeg 5.1 passes no frame times
constexpr int kStaleFrames = 45;                          // another clip (other still, other length)
constexpr int kSmallW = 160, kSmallH = 120, kSmallFrames = 15;

const std::string kTestDir = FREI0R_TEST_DIR;
const std::string kShared = kTestDir + "/shared";

std::string q(const std::string& s) {  // shell quoting
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

struct Proc {
    int code = -1;
    std::string out;  // stdout and stderr together
};

// Runs a shell command line with the hosts' environment, output captured.
Proc sh(const std::string& cmd, const std::string& log_file) {
    const std::string env = "export FREI0R_PATH=" + q(FREI0R_DIR) + " GST_REGISTRY=" + q(kTestDir + "/gst-registry.bin") +
                            " GST_REGISTRY_FORK=no; ";
    const std::string full = "( " + env + cmd + " ) > " + q(log_file) + " 2>&1 < /dev/null";
    const int status = std::system(full.c_str());
    Proc r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_text(log_file);
    return r;
}

std::string work_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string dir = kTestDir + "/" + info->test_suite_name() + "." + info->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

#define RUN_OK(dir, name, cmd)                                                       \
    [&] {                                                                            \
        const Proc r_ = sh(cmd, (dir) + "/" + (name) + ".out");                       \
        EXPECT_EQ(r_.code, 0) << (name) << " failed: " << (cmd) << "\n" << r_.out;   \
        return r_;                                                                   \
    }()

// melt 7.12 sometimes exits 0 having produced nothing at all: its consumer
// stops at once, with or without our filter (on a loaded 2-core machine: 3 of
// 25 plain real_time=-3 transcodes, 2 of 40 with real_time=-1; docs/frei0r.md),
// or hangs (a run that takes 1-3 s waited 180 s; stopped here after 60 s). A
// melt run whose OUT (output file, or pass 1's log) is then missing or empty is
// run again, up to kMeltTries runs in all, and said aloud; every other outcome
// is the test's to judge.
constexpr int kMeltTries = 5;
Proc melt_run(const std::string& dir, const std::string& name, const std::string& cmd, const std::string& out) {
    Proc r;
    for (int attempt = 1; attempt <= kMeltTries; ++attempt) {
        fs::remove(out);
        r = sh("timeout -k 5 60 " + cmd, dir + "/" + name + ".out");
        const bool nothing = !fs::exists(out) || fs::file_size(out) == 0;
        if (!((r.code == 0 && nothing) || r.code == 124 || r.code == 137)) break;
        std::printf("[ note     ] melt %s try %d: exit %d with %s (melt's own start-up failure)%s\n", name.c_str(),
                    attempt, r.code, fs::exists(out) ? "an empty output" : "no output",
                    attempt < kMeltTries ? "; running it again" : "");
    }
    EXPECT_EQ(r.code, 0) << name << " failed: " << cmd << "\n" << r.out;
    return r;
}

// Residual shake (px) of VIDEO against the world still, from aeroeval's JSON.
double shake(const std::string& video, const std::string& still, const std::string& dir) {
    const Proc r = sh(std::string(AEROEVAL_BIN) + " shake " + q(video) + " --image " + q(still) + " --json - 2>/dev/null",
                     dir + "/shake-" + fs::path(video).filename().string() + ".out");
    std::smatch m;
    if (r.code != 0 || !std::regex_search(r.out, m, std::regex("\"shake_px\":\\s*([0-9.eE+-]+)"))) {
        ADD_FAILURE() << "aeroeval shake " << video << " failed:\n" << r.out;
        return NAN;
    }
    return std::stod(m[1]);
}

int frame_count(const std::string& video, const std::string& dir) {
    const Proc r = sh(std::string(FFPROBE_BIN) +
                         " -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames -of csv=p=0 " +
                         q(video),
                     dir + "/probe.out");
    return r.code == 0 ? std::atoi(r.out.c_str()) : -1;
}

// The log's frame count ("frames N" header), -1 if missing.
int log_frames(const std::string& log) {
    std::smatch m;
    const std::string t = read_text(log);
    return std::regex_search(t, m, std::regex("\\nframes (\\d+)\\n")) ? std::stoi(m[1]) : -1;
}

// The log's motion lines without the time column (hosts differ in its unit),
// and its object (track) lines.
std::vector<std::string> motions(const std::string& log) {
    std::vector<std::string> out;
    std::istringstream in(read_text(log));
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("object ", 0) == 0) {  // no time column: compared whole
            out.push_back(line);
            continue;
        }
        if (line.rfind("frame ", 0) != 0) continue;
        std::istringstream t(line);
        std::string w, rest;
        std::vector<std::string> f;
        while (t >> w) f.push_back(w);
        for (size_t i = 0; i < f.size(); ++i)
            if (i != 2) rest += f[i] + " ";
        out.push_back(rest);
    }
    return out;
}

double ref_shake(const std::string& name) { return std::stod(read_text(kShared + "/" + name)); }

void expect_matches_aerohost(const std::string& host, double got, const std::string& ref_name,
                             const std::string& input_name) {
    const double ref = ref_shake(ref_name), input = ref_shake(input_name);
    std::printf("[ figures  ] %s residual shake %.4f px, aerohost %.4f px (difference %+.2f %%), input %.4f px\n",
                host.c_str(), got, ref, 100.0 * (got - ref) / ref, input);
    EXPECT_LE(std::fabs(got - ref), std::max(kShakeTolerance * ref, kShakeFloor)) << host << " vs aerohost";
    EXPECT_LT(got, 0.5 * input) << host << " did not stabilize";
}

bool have(const char* bin) { return bin[0] != '\0'; }

#define REQUIRE_HOST(bin, pkg)                                                                       \
    if (!have(bin)) {                                                                                \
        FAIL() << "host program not found at configure time; install " pkg " (scripts/install-deps.sh)"; \
    }

const std::string kClip = kShared + "/clip.mp4";
const std::string kOdd = kShared + "/odd.mp4";
const std::string kStale = kShared + "/stale.mp4";
const std::string kSmall = kShared + "/small.mp4";
const std::string kMovers = kShared + "/movers.mp4";  // vehicles driving across: tracks to draw
const std::string kStill = std::string(SAMPLES_DIR) + "/aero1.jpg";
const std::string kStaleStill = std::string(SAMPLES_DIR) + "/songdo_00003_1080p.jpg";

// ---- the three hosts' command lines (the pairs of docs/frei0r.md) --------

std::string ffmpeg_pass1(const std::string& in, const std::string& log) {
    return std::string(FFMPEG_BIN) + " -hide_banner -nostdin -loglevel error -i " + q(in) + " -vf " +
           q("frei0r=aerostab:y|" + log) + " -an -f null -";
}
std::string ffmpeg_pass2(const std::string& in, const std::string& log, const std::string& out,
                         const std::string& output_opts = "-c:v libx264 -crf 18 -preset veryfast") {
    return std::string(FFMPEG_BIN) + " -hide_banner -nostdin -loglevel error -y -i " + q(in) + " -vf " +
           q("frei0r=aerostab:n|" + log) + " " + output_opts + " " + q(out);
}
std::string melt_pass1(const std::string& in, const std::string& log, int real_time = -1) {
    return std::string(MELT_BIN) + " -quiet " + q(in) + " -attach frei0r.aerostab analyze=1 filename=" + q(log) +
           " -consumer null real_time=" + std::to_string(real_time) + " terminate_on_pause=1";
}
std::string melt_pass2(const std::string& in, const std::string& log, const std::string& out,
                       const std::string& output_opts = "vcodec=libx264 crf=18 preset=veryfast an=1") {
    return std::string(MELT_BIN) + " -quiet " + q(in) + " -attach frei0r.aerostab analyze=0 filename=" + q(log) +
           " -consumer " + q("avformat:" + out) + " " + output_opts + " real_time=-1 terminate_on_pause=1";
}
std::string gst_src(const std::string& in) {
    return std::string(GST_LAUNCH_BIN) + " -q filesrc location=" + q(in) + " ! decodebin ! videoconvert ! ";
}
std::string gst_pass1(const std::string& in, const std::string& log) {
    return gst_src(in) + "frei0r-filter-aerostab analyze=true filename=" + q(log) + " ! fakesink";
}
std::string gst_pass2(const std::string& in, const std::string& log, const std::string& out) {
    return gst_src(in) + "frei0r-filter-aerostab analyze=false filename=" + q(log) +
           " ! videoconvert ! y4menc ! filesink location=" + q(out);
}
std::string gst_pass2_raw(const std::string& in, const std::string& log, const std::string& out) {
    return gst_src(in) + "frei0r-filter-aerostab analyze=false filename=" + q(log) + " ! filesink location=" + q(out);
}

}  // namespace

// ---------------------------------------------------------------------------
// Fixture: the clips, made once.

TEST(Setup, Clips) {
    fs::remove_all(kShared);
    fs::create_directories(kShared);
    const std::string d = kShared;
    const std::string synth = std::string(AEROEVAL_BIN) + " synth --quiet --preset veryfast ";
    const auto clip_args = [](int w, int h, int frames) {
        return " --size " + std::to_string(w) + "x" + std::to_string(h) + " --frames " + std::to_string(frames);
    };
    RUN_OK(d, "synth-clip", synth + "--image " + q(kStill) + " -o " + q(kClip) + clip_args(kW, kH, kFrames) + " --seed 1");
    RUN_OK(d, "synth-odd",
           synth + "--image " + q(kStill) + " -o " + q(kOdd) + clip_args(kOddW, kOddH, kOddFrames) + " --seed 3");
    RUN_OK(d, "synth-stale",
           synth + "--image " + q(kStaleStill) + " -o " + q(kStale) + clip_args(kW, kH, kStaleFrames) + " --seed 2");
    RUN_OK(d, "synth-small",
           synth + "--image " + q(kStill) + " -o " + q(kSmall) + clip_args(kSmallW, kSmallH, kSmallFrames) + " --seed 4");
    RUN_OK(d, "synth-movers", synth + "--image " + q(kStill) + " -o " + q(kMovers) + clip_args(kW, kH, kFrames) +
                                  " --seed 5 --vehicles 3");
    ASSERT_EQ(frame_count(kClip, d), kFrames);
}

// Fixtures: aerohost's output and the residual shakes of it and of the input,
// which the two-pass tests compare a host with; one per clip, so they run
// side by side and only the tests comparing with them wait for them.
void make_reference(const std::string& clip, const std::string& name) {
    const std::string d = kShared, out = kShared + "/" + name + ".aerohost.mp4";
    RUN_OK(d, "aerohost-" + name,
           std::string(AEROHOST_BIN) + " -f " + q(ABI_PLUGIN) + " " + q(clip) + " -o " + q(out) + " --preset veryfast -q");
    std::ofstream(kShared + "/" + name + ".aerohost.shake") << shake(out, kStill, d);
    std::ofstream(kShared + "/" + name + ".input.shake") << shake(clip, kStill, d);
}

TEST(Setup, ReferenceClip) { make_reference(kClip, "clip"); }
TEST(Setup, ReferenceOdd) { make_reference(kOdd, "odd"); }

// ---------------------------------------------------------------------------
// Two passes in each host: every frame present, shake as aerohost's.

TEST(Frei0r, FfmpegTwoPass) {
    const std::string d = work_dir(), log = d + "/ff.log", out = d + "/ff.mp4";
    const Proc p1 = RUN_OK(d, "pass1", ffmpeg_pass1(kClip, log));
    EXPECT_NE(p1.out.find("pass 1 wrote " + log + ": 90 frames"), std::string::npos) << p1.out;
    EXPECT_EQ(log_frames(log), kFrames);
    EXPECT_NE(read_text(log).find("\ntimes host\n"), std::string::npos) << "ffmpeg keeps times at width 320";
    RUN_OK(d, "pass2", ffmpeg_pass2(kClip, log, out));
    EXPECT_EQ(frame_count(out, d), kFrames);
    expect_matches_aerohost("ffmpeg", shake(out, kStill, d), "clip.aerohost.shake", "clip.input.shake");
}

// ffmpeg 5.1 loses the frame time at most widths (it passes about -3e20):
// the filter numbers frames by arrival instead, in both passes.
TEST(Frei0r, FfmpegWithoutFrameTimes) {
    const std::string d = work_dir(), log = d + "/odd.log", out = d + "/odd.mp4";
    RUN_OK(d, "pass1", ffmpeg_pass1(kOdd, log));
    EXPECT_EQ(log_frames(log), kOddFrames);
    EXPECT_NE(read_text(log).find("\ntimes counted\n"), std::string::npos) << "expected ffmpeg to drop times here";
    RUN_OK(d, "pass2", ffmpeg_pass2(kOdd, log, out));
    EXPECT_EQ(frame_count(out, d), kOddFrames);
    expect_matches_aerohost("ffmpeg (no frame times)", shake(out, kStill, d), "odd.aerohost.shake",
                            "odd.input.shake");
}

TEST(Frei0r, MeltTwoPass) {
    REQUIRE_HOST(MELT_BIN, "melt");
    const std::string d = work_dir(), log = kTestDir + "/melt-rt1.log", out = d + "/melt.mp4";
    const Proc p1 = melt_run(d, "pass1", melt_pass1(kClip, log), log);
    EXPECT_NE(p1.out.find("pass 1 wrote " + log + ": 90 frames"), std::string::npos) << p1.out;
    EXPECT_EQ(log_frames(log), kFrames);
    melt_run(d, "pass2", melt_pass2(kClip, log, out), out);
    EXPECT_EQ(frame_count(out, d), kFrames);
    expect_matches_aerohost("melt", shake(out, kStill, d), "clip.aerohost.shake", "clip.input.shake");
}

// MLT with worker threads (real_time=-3) makes one filter instance per thread
// and splits the frames between them: the shared pass-1 analysis must give
// the same log as real_time=-1 (MeltTwoPass's), and pass 2 the same frames.
TEST(Frei0r, MeltThreadsGiveTheSameLog) {
    REQUIRE_HOST(MELT_BIN, "melt");
    const std::string d = work_dir(), log = d + "/melt-rt3.log", single = kTestDir + "/melt-rt1.log";
    ASSERT_TRUE(fs::exists(single)) << "needs Frei0r.MeltTwoPass's log";
    melt_run(d, "pass1", melt_pass1(kClip, log, -3), log);
    const std::string text = read_text(log);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex("# frei0r: frames (\\d+) instances (\\d+) repeats (\\d+) late (\\d+)")))
        << text.substr(0, 2000);
    std::printf("[ figures  ] melt real_time=-3: %s frames from %s instances, %s repeats ignored, %s late\n",
                m[1].str().c_str(), m[2].str().c_str(), m[3].str().c_str(), m[4].str().c_str());
    EXPECT_GT(std::stoi(m[2]), 1) << "MLT used one instance: the test proves nothing";
    EXPECT_EQ(std::stoi(m[4]), 0);
    EXPECT_EQ(motions(log), motions(single));
    // Pass 2 is per frame: threads give the very same frames.
    const std::string raw_opts = "f=rawvideo pix_fmt=rgba an=1";
    const std::string one = d + "/rt1.rgba", three = d + "/rt3.rgba";
    melt_run(d, "pass2-rt1", melt_pass2(kClip, single, one, raw_opts), one);
    std::string cmd = melt_pass2(kClip, single, three, raw_opts);
    cmd.replace(cmd.find("real_time=-1"), 12, "real_time=-3");
    melt_run(d, "pass2-rt3", cmd, three);
    EXPECT_EQ(fs::file_size(one), uintmax_t(kW) * kH * 4 * kFrames);
    EXPECT_TRUE(read_text(one) == read_text(three)) << "pass 2 with real_time=-3 differs from real_time=-1";

    // With moving objects, the tracks too are the same whatever the threads.
    const std::string m1 = d + "/movers-rt1.log", m3 = d + "/movers-rt3.log";
    melt_run(d, "movers-rt1", melt_pass1(kMovers, m1), m1);
    const Proc p3 = melt_run(d, "movers-rt3", melt_pass1(kMovers, m3, -3), m3);
    EXPECT_EQ(p3.out.find("too late"), std::string::npos) << p3.out;
    const auto a = motions(m1), b = motions(m3);
    const auto objects = std::count_if(a.begin(), a.end(), [](const std::string& l) { return l.rfind("object ", 0) == 0; });
    std::printf("[ figures  ] melt movers clip: %zu object records with real_time=-1\n", size_t(objects));
    EXPECT_GT(objects, 0) << "pass 1 found no tracks: the comparison proves nothing";
    EXPECT_EQ(a, b);
}

// Pass 1 tracks the moving objects (as aerohost -p detect=integrated) and
// pass 2 with draw_tracks draws them: red boxes where the vehicles are, and
// nothing else changes.
TEST(Frei0r, FfmpegDrawsTracks) {
    const std::string d = work_dir(), log = d + "/movers.log";
    RUN_OK(d, "pass1", ffmpeg_pass1(kMovers, log));
    const std::string text = read_text(log);
    size_t records = 0;
    for (size_t p = text.find("\nobject "); p != std::string::npos; p = text.find("\nobject ", p + 1)) ++records;
    ASSERT_GT(records, 30u) << "pass 1 logged no tracks";
    const std::string raw = "-f rawvideo -pix_fmt rgba", plain = d + "/plain.rgba", boxed = d + "/boxed.rgba";
    RUN_OK(d, "pass2-plain", ffmpeg_pass2(kMovers, log, plain, raw));
    // Positional: analyze|filename|smoothing|border|zoom|max_zoom|smoother|draw_tracks (docs/frei0r.md).
    RUN_OK(d, "pass2-boxed",
           std::string(FFMPEG_BIN) + " -hide_banner -nostdin -loglevel error -y -i " + q(kMovers) + " -vf " +
               q("frei0r=aerostab:n|" + log + "|0.15|0|0|0.1|0|y") + " " + raw + " " + q(boxed));
    const std::string a = read_text(plain), b = read_text(boxed);
    const size_t frame_bytes = size_t(kW) * kH * 4;
    ASSERT_EQ(a.size(), frame_bytes * kFrames);
    ASSERT_EQ(b.size(), a.size());
    size_t changed = 0, red = 0, frames_with_boxes = 0;
    for (size_t f = 0; f < size_t(kFrames); ++f) {
        size_t in_frame = 0;
        for (size_t i = f * frame_bytes; i < (f + 1) * frame_bytes; i += 4) {
            if (std::memcmp(&a[i], &b[i], 3) == 0) continue;
            ++in_frame;
            const auto* px = reinterpret_cast<const unsigned char*>(&b[i]);
            red += px[0] > 180 && px[1] < 90 && px[2] < 90;
        }
        changed += in_frame;
        frames_with_boxes += in_frame > 0;
    }
    std::printf("[ figures  ] draw_tracks: %zu object records, boxes in %zu of %d frames, %zu pixels changed, "
                "%.1f %% of them red\n",
                records, frames_with_boxes, kFrames, changed, 100.0 * red / std::max<size_t>(1, changed));
    EXPECT_GT(frames_with_boxes, size_t(kFrames) / 2);
    // Anti-aliased id text and edges blend with the picture; the bulk is pure red.
    EXPECT_GT(red, changed * 6 / 10);
    EXPECT_LT(changed, frame_bytes / 4 * kFrames / 20) << "the overlay should be thin boxes, not a changed picture";
}

TEST(Frei0r, GstTwoPass) {
    REQUIRE_HOST(GST_LAUNCH_BIN, "gstreamer1.0-tools gstreamer1.0-plugins-bad");
    const std::string d = work_dir(), log = d + "/gst.log", out = d + "/gst.y4m";
    const Proc p1 = RUN_OK(d, "pass1", gst_pass1(kClip, log));
    EXPECT_NE(p1.out.find("pass 1 wrote " + log + ": 90 frames"), std::string::npos) << p1.out;
    EXPECT_EQ(log_frames(log), kFrames);
    RUN_OK(d, "pass2", gst_pass2(kClip, log, out));
    EXPECT_EQ(frame_count(out, d), kFrames);
    expect_matches_aerohost("gst-launch-1.0", shake(out, kStill, d), "clip.aerohost.shake", "clip.input.shake");
}

// ---------------------------------------------------------------------------
// Pass 2 with a missing log, a log from another clip, a log for another frame
// size: its message on stderr, and every frame exactly as the host decoded it.

namespace {

struct HostCase {
    std::string name;
    std::function<std::string(const std::string& in, const std::string& log)> pass1;
    // pass 2 into raw RGBA (the filter's own format), and the same without the filter
    std::function<std::string(const std::string& log, const std::string& out)> pass2_raw;
    std::function<std::string(const std::string& out)> plain_raw;
};

void check_bad_logs(const HostCase& h) {
    const std::string d = work_dir();
    // melt runs get melt_run's retry of its own start-up failure; the others run once.
    const auto run = [&](const std::string& name, const std::string& cmd, const std::string& out) {
        return h.name == "melt" ? melt_run(d, name, cmd, out) : RUN_OK(d, name, cmd);
    };
    const std::string plain = d + "/plain.rgba";
    run("plain", h.plain_raw(plain), plain);
    const uintmax_t expect_bytes = uintmax_t(kW) * kH * 4 * kFrames;
    ASSERT_EQ(fs::file_size(plain), expect_bytes) << "the host's plain decode";
    const std::string plain_bytes = read_text(plain);

    const std::string stale = d + "/stale.log", small = d + "/small.log";
    run("stale-pass1", h.pass1(kStale, stale), stale);
    run("small-pass1", h.pass1(kSmall, small), small);
    ASSERT_EQ(log_frames(stale), kStaleFrames);
    ASSERT_EQ(log_frames(small), kSmallFrames);

    struct Case {
        std::string name, log, message;
    };
    const std::vector<Case> cases = {
        {"missing", d + "/no-such.log", "cannot read the log " + d + "/no-such.log: No such file or directory"},
        {"other-clip", stale, "does not look like frame 0 analysed in pass 1"},
        {"other-size", small, std::to_string(kSmallW) + "x" + std::to_string(kSmallH)},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(h.name + " pass 2 with log: " + c.name);
        const std::string out = d + "/" + c.name + ".rgba";
        const Proc r = run("pass2-" + c.name, h.pass2_raw(c.log, out), out);
        EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("frames pass through unchanged"), std::string::npos) << r.out;
        EXPECT_TRUE(std::regex_search(r.out, std::regex(": 0 frames stabilized, \\d+ passed through unchanged")))
            << r.out;
        ASSERT_TRUE(fs::exists(out));
        EXPECT_EQ(fs::file_size(out), expect_bytes) << "every frame present";
        EXPECT_TRUE(read_text(out) == plain_bytes) << "frames not unchanged";
        // The message comes once, not once per frame.
        size_t n = 0;
        for (size_t p = r.out.find(c.message); p != std::string::npos; p = r.out.find(c.message, p + 1)) ++n;
        EXPECT_EQ(n, 1u) << r.out;
    }
}

}  // namespace

TEST(Frei0r, FfmpegBadLogs) {
    check_bad_logs({"ffmpeg", ffmpeg_pass1,
                    [](const std::string& log, const std::string& out) {
                        return ffmpeg_pass2(kClip, log, out, "-f rawvideo -pix_fmt rgba");
                    },
                    [](const std::string& out) {
                        return std::string(FFMPEG_BIN) + " -hide_banner -nostdin -loglevel error -y -i " + q(kClip) +
                               " -vf format=rgba -f rawvideo -pix_fmt rgba " + q(out);
                    }});
}

TEST(Frei0r, MeltBadLogs) {
    REQUIRE_HOST(MELT_BIN, "melt");
    check_bad_logs({"melt", [](const std::string& in, const std::string& log) { return melt_pass1(in, log); },
                    [](const std::string& log, const std::string& out) {
                        return melt_pass2(kClip, log, out, "f=rawvideo pix_fmt=rgba an=1");
                    },
                    [](const std::string& out) {
                        return std::string(MELT_BIN) + " -quiet " + q(kClip) + " -consumer " + q("avformat:" + out) +
                               " f=rawvideo pix_fmt=rgba an=1 real_time=-1 terminate_on_pause=1";
                    }});
}

TEST(Frei0r, GstBadLogs) {
    REQUIRE_HOST(GST_LAUNCH_BIN, "gstreamer1.0-tools gstreamer1.0-plugins-bad");
    check_bad_logs({"gst-launch-1.0", gst_pass1,
                    [](const std::string& log, const std::string& out) { return gst_pass2_raw(kClip, log, out); },
                    [](const std::string& out) {
                        return gst_src(kClip) + "video/x-raw,format=RGBA ! filesink location=" + q(out);
                    }});
}

// ---------------------------------------------------------------------------
// Hosts construct instances just to read defaults: that must work and touch
// no file; the parameters come in the documented order.

TEST(Frei0r, QueryTouchesNoFile) {
    const std::string d = work_dir();
    const std::string empty = d + "/cwd";
    fs::create_directories(empty);
    std::vector<std::string> cmds;
    if (have(MELT_BIN)) cmds.push_back("cd " + q(empty) + " && " + MELT_BIN + " -query filter=frei0r.aerostab");
    if (have(GST_INSPECT_BIN)) cmds.push_back("cd " + q(empty) + " && " + GST_INSPECT_BIN + " frei0r-filter-aerostab");
    ASSERT_FALSE(cmds.empty()) << "neither melt nor gst-inspect-1.0 found";
    for (const auto& cmd : cmds) {
        const Proc r = RUN_OK(d, "query", cmd);
        EXPECT_NE(r.out.find("analyze"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("filename"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("smoothing"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("draw"), std::string::npos) << r.out;  // draw_tracks / draw-tracks
    }
    if (have(MELT_BIN)) {
        const Proc r = sh("cd " + q(empty) + " && " + MELT_BIN + " -query filter=frei0r.aerostab", d + "/order.out");
        const size_t a = r.out.find("title: analyze"), f = r.out.find("title: filename"),
                     s = r.out.find("title: smoothing");
        EXPECT_TRUE(a != std::string::npos && a < f && f < s) << r.out;
    }
    EXPECT_TRUE(fs::is_empty(empty)) << "a host's query wrote a file";
}
