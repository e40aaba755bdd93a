// test_damaged_inputs.cpp — aerohost on damaged and unusual inputs, and when
// the disk fills up. Clips are made at test time with the ffmpeg CLI (lavfi)
// and damaged with aerostab_damage (tests/tools/damage.cpp); what aerohost
// writes is compared with what FFmpeg itself decodes from the same input
// (ffmpeg / ffprobe), frame by frame and timestamp by timestamp.
//
// Clips are made once into HOST_TEST_DIR/clips-damaged-v1 (atomically, so
// parallel ctest processes share them); each test works in its own fresh
// directory HOST_TEST_DIR/work/<Suite>.<Test>. The stabilizing runs use the
// real plugin when the whole project is built (the fake pass-through
// plugin otherwise).

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

#ifdef REAL_PLUGIN
const char* const kStabPlugin = REAL_PLUGIN;
#else
const char* const kStabPlugin = FAKE_PLUGIN;
#endif

using Result = test_support::MergedRun;

std::string describe(const Result& r) { return "exit " + std::to_string(r.code) + "\noutput:\n" + r.out; }

Result run(const std::vector<std::string>& args, const std::string& cwd = "", rlim_t fsize_limit = 0) {
    return test_support::run_merged(args, cwd, fsize_limit);
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    return s;
}

// --- clips -------------------------------------------------------------------

std::string clip_dir() { return std::string(HOST_TEST_DIR) + "/clips-damaged-v1"; }

// `name` in the clip cache, made by `make(tmp_path)` unless it exists.
template <class Make>
std::string cached(const std::string& name, Make make) {
    const std::string path = clip_dir() + "/" + name;
    if (fs::exists(path)) return path;
    fs::create_directories(clip_dir());
    const std::string tmp = clip_dir() + "/.tmp-" + std::to_string(getpid()) + "-" + name;
    const Result r = make(tmp);
    if (r.code != 0 || !fs::exists(tmp)) {
        ADD_FAILURE() << "making " << name << " failed: " << describe(r);
        return path;
    }
    fs::rename(tmp, path);
    return path;
}

std::string ffmpeg_clip(const std::string& name, std::vector<std::string> args) {
    return cached(name, [&](const std::string& tmp) {
        std::vector<std::string> cmd = {FFMPEG_BIN, "-nostdin", "-v", "error", "-y"};
        cmd.insert(cmd.end(), args.begin(), args.end());
        // the container from the real name (the temporary one ends the same way)
        cmd.push_back(tmp);
        return run(cmd);
    });
}

std::string damaged(const std::string& name, const std::vector<std::string>& mode_in, std::vector<std::string> opts) {
    return cached(name, [&](const std::string& tmp) {
        std::vector<std::string> cmd = {DAMAGE_BIN};
        cmd.insert(cmd.end(), mode_in.begin(), mode_in.end());
        cmd.push_back(tmp);
        cmd.insert(cmd.end(), opts.begin(), opts.end());
        return run(cmd);
    });
}

// 3 s, 320x240, 30 fps (90 frames) H.264 with B-frames, a keyframe a second,
// 48 kHz AAC; the index first (+faststart) so that a truncated copy still opens.
std::string mp4_clip() {
    return ffmpeg_clip("src30.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=30", "-f", "lavfi", "-i",
                                     "sine=frequency=440:sample_rate=48000", "-t", "3", "-c:v", "libx264", "-preset",
                                     "veryfast", "-pix_fmt", "yuv420p", "-g", "30", "-c:a", "aac", "-b:a", "64k",
                                     "-movflags", "+faststart"});
}

// The same in Matroska (which states the duration, not the frame count).
std::string mkv_clip() {
    return ffmpeg_clip("src30.mkv", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=30", "-f", "lavfi", "-i",
                                     "sine=frequency=440:sample_rate=48000", "-t", "3", "-c:v", "libx264", "-preset",
                                     "veryfast", "-pix_fmt", "yuv420p", "-g", "30", "-c:a", "aac", "-b:a", "64k"});
}

// MPEG-TS, as many recorders write.
std::string ts_clip() {
    return ffmpeg_clip("src30.ts", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=30", "-t", "3", "-c:v",
                                    "libx264", "-preset", "veryfast", "-pix_fmt", "yuv420p", "-g", "30"});
}

// 40 shaky aerial frames (the bundled sample), 320x240.
std::string shaky_clip() {
    return ffmpeg_clip("shaky40.mp4", {"-i", AEROSTAB_SAMPLES_DIR "/aero_shaky.mp4", "-frames:v", "40", "-vf",
                                       "scale=320:240", "-c:v", "libx264", "-preset", "veryfast", "-crf", "18"});
}

// testsrc2 at `size`, `frames` frames, coded in `pix_fmt`.
std::string format_clip(const std::string& name, const std::string& size, int frames, const std::string& pix_fmt,
                        const std::string& preset = "veryfast") {
    return ffmpeg_clip(name, {"-f", "lavfi", "-i", "testsrc2=size=" + size + ":rate=25", "-frames:v",
                              std::to_string(frames), "-c:v", "libx264", "-preset", preset, "-pix_fmt", pix_fmt});
}

// --- what FFmpeg makes of a file ------------------------------------------------------

std::string ffprobe(const std::vector<std::string>& args) {
    std::vector<std::string> cmd = {FFPROBE_BIN, "-v", "quiet"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    const Result r = run(cmd);
    EXPECT_EQ(r.code, 0) << describe(r);
    return trim(r.out);
}

// Presentation times (s) of every frame the decoder gives, in output order.
std::vector<double> frame_times(const std::string& path) {
    std::istringstream ss(ffprobe({"-select_streams", "v:0", "-show_entries", "frame=best_effort_timestamp_time",
                                   "-of", "csv=p=0", path}));
    std::vector<double> t;
    std::string line;
    while (std::getline(ss, line)) {
        line = trim(line.substr(0, line.find(',')));  // a frame with side data gets a trailing ","
        if (line.empty()) continue;
        char* end = nullptr;
        const double v = std::strtod(line.c_str(), &end);
        EXPECT_TRUE(end && *end == '\0') << "ffprobe gave '" << line << "' for " << path;
        t.push_back(v);
    }
    return t;
}

// Frames the ffmpeg CLI decodes (its own threading and error handling).
size_t ffmpeg_decoded_frames(const std::string& path) {
    const Result r = run({FFMPEG_BIN, "-nostdin", "-v", "quiet", "-i", path, "-map", "0:v:0", "-f", "framecrc", "-"});
    EXPECT_EQ(r.code, 0) << describe(r);
    std::istringstream ss(r.out);
    std::string line;
    size_t n = 0;
    while (std::getline(ss, line))
        if (!line.empty() && line[0] != '#') ++n;
    return n;
}

std::string stream_field(const std::string& path, const std::string& field) {
    const std::string s = ffprobe({"-select_streams", "v:0", "-show_entries", "stream=" + field, "-of", "csv=p=0", path});
    return s.substr(0, s.find('\n'));  // MPEG-TS lists the stream under its program too
}

// Every frame FFmpeg decodes from `in` is in `out`, at the same time.
void expect_same_frames(const std::string& in, const std::string& out) {
    const std::vector<double> a = frame_times(in), b = frame_times(out);
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(b.size(), a.size()) << "frame count of " << out << " vs " << in;
    for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(b[i], a[i], 5e-4) << "frame " << i;
}

// --- fixture --------------------------------------------------------------------

class Damaged : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = std::string(HOST_TEST_DIR) + "/work/" + t->test_suite_name() + "." + t->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }

    std::string path(const std::string& name) const { return dir_ + "/" + name; }

    // aerohost with warnings on (no -q), ultrafast x264.
    Result host(const std::string& plugin, std::vector<std::string> args, rlim_t fsize_limit = 0) const {
        std::vector<std::string> cmd = {AEROHOST_BIN, "-f", plugin, "--preset", "ultrafast"};
        cmd.insert(cmd.end(), args.begin(), args.end());
        return run(cmd, dir_, fsize_limit);
    }

    std::vector<std::string> listing() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    void expect_only(const std::vector<std::string>& allowed) const {
        for (const auto& n : listing())
            EXPECT_TRUE(std::find(allowed.begin(), allowed.end(), n) != allowed.end())
                << "left behind in the work dir: " << n;
    }

    // Stabilizes `in` to out.mp4: exit 0, every frame at its time, same size.
    Result stabilize(const std::string& in, const std::string& plugin = kStabPlugin) const {
        const Result r = host(plugin, {in, "-o", path("out.mp4")});
        EXPECT_EQ(r.code, 0) << describe(r);
        if (r.code == 0) {
            expect_same_frames(in, path("out.mp4"));
            EXPECT_EQ(stream_field(path("out.mp4"), "width,height"), stream_field(in, "width,height"));
        }
        return r;
    }

    std::string dir_;
};

int count_lines_with(const std::string& text, const std::string& needle) {
    int n = 0;
    for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
    return n;
}

// --- the damage tool itself ------------------------------------------------------------

TEST_F(Damaged, DamageToolRejectsBadUsage) {
    const std::string in = mp4_clip(), out = path("x.mp4");
    struct Case {
        std::vector<std::string> args;
        int code;
        const char* needle;
    } cases[] = {
        {{}, 2, "no mode given"},
        {{"mangle", in, out}, 2, "unknown mode 'mangle'"},
        {{"truncate", in, out}, 2, "truncate needs --fraction"},
        {{"truncate", in, out, "--fraction", "1.5"}, 2, "--fraction must be a number between 0 and 1"},
        {{"truncate", in, "--fraction", "0.5"}, 2, "needs IN and OUT"},
        {{"corrupt", in, out, "--bytes", "0"}, 2, "--bytes must be an integer 1.."},
        {{"corrupt", in, out, "--bytes", "3", "--every", "2"}, 2, "option --every does not apply to corrupt"},
        {{"corrupt", ts_clip(), out, "--bytes", "3"}, 1, "cannot locate the video packet payloads"},
        {{"drop", in, out}, 2, "exactly one of --every K and --packets LIST"},
        {{"drop", in, out, "--every", "1"}, 2, "--every must be an integer 2.."},
        {{"drop", in, out, "--packets", "3,x"}, 2, "--packets item must be an integer"},
        {{"drop", in, out, "--packets", "500"}, 2, "has only 90 video packets"},
        {{"freeze", in, out, "--at", "85", "--count", "10"}, 2, "has only 90 frames"},
        {{"truncate", path("missing.mp4"), out, "--fraction", "0.5"}, 1, "cannot read"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> cmd = {DAMAGE_BIN};
        cmd.insert(cmd.end(), c.args.begin(), c.args.end());
        const Result r = run(cmd);
        EXPECT_EQ(r.code, c.code) << c.needle << "\n" << describe(r);
        EXPECT_NE(r.out.find(c.needle), std::string::npos) << "expected '" << c.needle << "' in\n" << r.out;
        EXPECT_FALSE(fs::exists(out)) << "OUT left behind for " << c.needle;
    }
    const Result h = run({DAMAGE_BIN, "--help"});
    EXPECT_EQ(h.code, 0);
    EXPECT_NE(h.out.find("usage: aerostab_damage truncate IN OUT --fraction F"), std::string::npos);
}

TEST_F(Damaged, DamageToolDoesWhatItSays) {
    const std::string in = mp4_clip();
    EXPECT_EQ(frame_times(in).size(), 90u);
    // drop: 12 of the 90 packets are gone, the rest keep their times
    const std::string dropped = damaged("drop7.mp4", {"drop", in}, {"--every", "7"});
    EXPECT_EQ(ffprobe({"-select_streams", "v:0", "-count_packets", "-show_entries", "stream=nb_read_packets", "-of",
                       "csv=p=0", dropped}),
              "78");
    // freeze: frame count and times unchanged
    const std::string frozen = damaged("freeze.mp4", {"freeze", in}, {"--at", "20", "--count", "5"});
    const auto a = frame_times(in), b = frame_times(frozen);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 5e-4) << i;
    // truncate: the byte count asked for
    const std::string cut = damaged("cut50.mp4", {"truncate", in}, {"--fraction", "0.5"});
    EXPECT_EQ(fs::file_size(cut), fs::file_size(in) / 2);
    // corrupt: same size, the header untouched, some bytes differ
    const std::string bad = damaged("corrupt-s5.mp4", {"corrupt", in}, {"--bytes", "25", "--seed", "5"});
    ASSERT_EQ(fs::file_size(bad), fs::file_size(in));
    std::ifstream fa(in, std::ios::binary), fb(bad, std::ios::binary);
    std::string sa((std::istreambuf_iterator<char>(fa)), {}), sb((std::istreambuf_iterator<char>(fb)), {});
    size_t diff = 0, first = sa.size();
    for (size_t i = 0; i < sa.size(); ++i)
        if (sa[i] != sb[i]) {
            ++diff;
            first = std::min(first, i);
        }
    EXPECT_EQ(diff, 25u);
    EXPECT_GT(first, sa.find("mdat"));  // faststart: moov first, payloads after
}

// --- truncated recordings ----------------------------------------------------------------

// Cut off mid-frame: every frame FFmpeg can decode is in the output, and the
// warning says how much was lost (the mp4 index promises 90 frames, 3 s).
TEST_F(Damaged, TruncatedMp4KeepsEveryDecodableFrameAndSaysWhatWasLost) {
    const std::string in = damaged("cut68.mp4", {"truncate", mp4_clip()}, {"--fraction", "0.68"});
    const size_t decodable = ffmpeg_decoded_frames(in);
    ASSERT_GT(decodable, 30u);
    ASSERT_LT(decodable, 90u);
    const Result r = stabilize(in);
    EXPECT_EQ(frame_times(path("out.mp4")).size(), decodable);
    char expect[160];
    std::snprintf(expect, sizeof expect,
                  "aerohost: warning: %s: input ends early: %zu of 90 frames decoded (container says 3.00 s, "
                  "last frame ends at %.2f s)",
                  in.c_str(), decodable, decodable / 30.0);
    EXPECT_NE(r.out.find(expect), std::string::npos) << "expected\n" << expect << "\nin\n" << r.out;
    EXPECT_EQ(count_lines_with(r.out, "input ends early"), 1);  // once, not once per pass
    expect_only({"out.mp4", "out.mp4.log"});
}

TEST_F(Damaged, TruncatedMatroskaSaysWhereItEnds) {
    const std::string in = damaged("cut60.mkv", {"truncate", mkv_clip()}, {"--fraction", "0.6"});
    const size_t decodable = ffmpeg_decoded_frames(in);
    ASSERT_GT(decodable, 20u);
    ASSERT_LT(decodable, 90u);
    const Result r = stabilize(in, FAKE_PLUGIN);
    EXPECT_EQ(frame_times(path("out.mp4")).size(), decodable);
    // Matroska states the duration, not the frame count
    const std::regex re("aerohost: warning: .*cut60\\.mkv: input ends early: " + std::to_string(decodable) +
                        " frames decoded \\(container says 3\\.0[0-2] s, last frame ends at [0-9.]+ s\\)");
    EXPECT_TRUE(std::regex_search(r.out, re)) << r.out;
}

TEST_F(Damaged, TruncatedTransportStreamKeepsEveryDecodableFrame) {
    // MPEG-TS has no index or stated length: nothing to compare with, so no warning about the end.
    const std::string in = damaged("cut55.ts", {"truncate", ts_clip()}, {"--fraction", "0.55"});
    const size_t decodable = ffmpeg_decoded_frames(in);
    ASSERT_GT(decodable, 20u);
    ASSERT_LT(decodable, 90u);
    stabilize(in, FAKE_PLUGIN);
    EXPECT_EQ(frame_times(path("out.mp4")).size(), decodable);
}

TEST_F(Damaged, TruncatedInputWithSeparatePasses) {
    // pass 2 alone meets the same frames pass 1 analysed: it takes their count
    // from the log, not from the container (whose index says 90)
    const std::string in = damaged("cut68.mp4", {"truncate", mp4_clip()}, {"--fraction", "0.68"});
    for (const char* plugin : {FAKE_PLUGIN, kStabPlugin}) {
        fs::remove(path("out.mp4"));
        const Result r1 = host(plugin, {in, "--pass", "1", "--log", path("a.log")});
        ASSERT_EQ(r1.code, 0) << describe(r1);
        EXPECT_NE(r1.out.find("input ends early"), std::string::npos) << r1.out;
        const Result r2 = host(plugin, {in, "--pass", "2", "--log", path("a.log"), "-o", path("out.mp4")});
        ASSERT_EQ(r2.code, 0) << plugin << "\n" << describe(r2);
        EXPECT_NE(r2.out.find("input ends early"), std::string::npos) << r2.out;
        expect_same_frames(in, path("out.mp4"));
    }
}

// ... but when the frames really differ from the log's (a log of the whole
// recording, pass 2 over a truncated copy), pass 2 refuses and leaves nothing.
TEST_F(Damaged, PassTwoAloneRefusesAnotherFrameCountThanTheLogs) {
    const std::string whole = mp4_clip();
    const std::string cut = damaged("cut68.mp4", {"truncate", whole}, {"--fraction", "0.68"});
    const size_t decodable = ffmpeg_decoded_frames(cut);
    for (const char* plugin : {FAKE_PLUGIN, kStabPlugin}) {
        const Result r1 = host(plugin, {whole, "--pass", "1", "--log", path("whole.log")});
        ASSERT_EQ(r1.code, 0) << describe(r1);
        const Result r2 = host(plugin, {cut, "--pass", "2", "--log", path("whole.log"), "-o", path("out.mp4")});
        EXPECT_EQ(r2.code, 1) << describe(r2);
        const std::string want = "aerohost: pass 2 decoded " + std::to_string(decodable) + " frames of '" + cut +
                                 "', but the log '" + path("whole.log") + "' has 90";
        EXPECT_NE(r2.out.find(want), std::string::npos) << "expected\n" << want << "\nin\n" << r2.out;
        expect_only({"whole.log"});
    }
}

// --- corrupt bytes, dropped packets ----------------------------------------------------------

TEST_F(Damaged, CorruptPayloadBytesKeepEveryDecodedFrameAndItsTime) {
    // damaged frames are concealed by the decoder, not dropped: all 90 come out here
    const std::string in = damaged("corrupt40-s2.mp4", {"corrupt", mp4_clip()},
                                   {"--bytes", "40", "--seed", "2", "--skip-packets", "1"});
    stabilize(in, FAKE_PLUGIN);
    const std::string in3 = damaged("corrupt200-s3.mkv", {"corrupt", mkv_clip()},
                                    {"--bytes", "200", "--seed", "3", "--skip-packets", "1"});
    Result r = host(FAKE_PLUGIN, {in3, "-o", path("out3.mp4")});
    ASSERT_EQ(r.code, 0) << describe(r);
    expect_same_frames(in3, path("out3.mp4"));
}

TEST_F(Damaged, DroppedPacketsKeepEveryDecodedFrameAndItsTime) {
    const std::string in = damaged("drop7.mp4", {"drop", mp4_clip()}, {"--every", "7"});
    stabilize(in, FAKE_PLUGIN);
    const std::string in2 = damaged("drop-list.mkv", {"drop", mkv_clip()}, {"--packets", "10,11,40-42"});
    Result r = host(FAKE_PLUGIN, {in2, "-o", path("out2.mp4")});
    ASSERT_EQ(r.code, 0) << describe(r);
    expect_same_frames(in2, path("out2.mp4"));
}

// --- frozen (repeated) frames -------------------------------------------------------------

TEST_F(Damaged, FrozenFramesShowNoMotionAndEveryFrameIsKept) {
#ifndef REAL_PLUGIN
    GTEST_SKIP() << "needs the real plugin (aerostab_plugin is not part of this build)";
#else
    const int at = 15, count = 6;
    const std::string in = damaged("shaky40-freeze.mp4", {"freeze", shaky_clip()},
                                   {"--at", std::to_string(at), "--count", std::to_string(count)});
    stabilize(in);
    // The log: frames at+1 .. at+count repeat frame `at`, so their motion is
    // (near) identity and they are measured, not failed; what follows the
    // freeze catches up.
    std::ifstream log(path("out.mp4.log"));
    std::string line;
    int seen = 0;
    while (std::getline(log, line)) {
        std::istringstream ss(line);
        std::string tag, flags;
        long long k = -1;
        double t = 0, scale = 0, angle = 0, tx = 0, ty = 0, matches = 0, inliers = 0, conf = 0;
        if (!(ss >> tag >> k >> t >> scale >> angle >> tx >> ty >> matches >> inliers >> conf >> flags) ||
            tag != "frame")
            continue;
        if (k <= at || k > at + count) continue;
        ++seen;
        EXPECT_EQ(flags, "-") << line;
        EXPECT_NEAR(scale, 1.0, 1e-3) << line;
        EXPECT_NEAR(angle, 0.0, 1e-3) << line;
        EXPECT_NEAR(tx, 0.0, 0.1) << line;
        EXPECT_NEAR(ty, 0.0, 0.1) << line;
    }
    EXPECT_EQ(seen, count);
#endif
}

// --- sizes and chroma formats ---------------------------------------------------------------

// Output pixel formats (see README / media.hpp): a planar YUV source keeps its
// chroma format and depth (yuv444p for odd sizes that 4:2:0 cannot code);
// other sources come out yuv420p (yuv444p for odd sizes), 8-bit.
TEST_F(Damaged, Tiny16x16) {
    const std::string in = format_clip("tiny16.mp4", "16x16", 20, "yuv420p");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "pix_fmt"), "yuv420p");
}

TEST_F(Damaged, Odd641x481) {
    // (testsrc2 itself makes even sizes only)
    const std::string in = ffmpeg_clip("odd641x481.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25",
                                                          "-frames:v", "15", "-vf", "scale=641:481", "-c:v", "libx264",
                                                          "-preset", "veryfast", "-pix_fmt", "yuv444p"});
    ASSERT_EQ(stream_field(in, "width,height"), "641,481");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "width,height,pix_fmt"), "641,481,yuv444p");
}

TEST_F(Damaged, Chroma422EightBit) {
    const std::string in = format_clip("c422.mp4", "320x240", 20, "yuv422p");
    ASSERT_EQ(stream_field(in, "pix_fmt"), "yuv422p");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "pix_fmt"), "yuv422p");
}

TEST_F(Damaged, Chroma444EightBit) {
    const std::string in = format_clip("c444.mp4", "320x240", 20, "yuv444p");
    ASSERT_EQ(stream_field(in, "pix_fmt"), "yuv444p");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "pix_fmt"), "yuv444p");
}

// A source format with no planar path (NV12 here) goes through BGR and comes out yuv420p.
TEST_F(Damaged, Nv12SourceFallsBackToBgr) {
    const std::string in = ffmpeg_clip("nv12.mkv", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-frames:v",
                                                    "12", "-pix_fmt", "nv12", "-c:v", "rawvideo"});
    ASSERT_EQ(stream_field(in, "pix_fmt"), "nv12");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "pix_fmt"), "yuv420p");
}

// 10-bit end to end with the real plugin: a 10-bit H.264 clip with known
// shake (the bundled still, cropped by +-12 x +-9 px sinusoids) comes out
// 10-bit, every frame at its time, with its colour tags, and stabilized
// (aeroeval shake, registered to the still).
TEST_F(Damaged, TenBitShakyClipIsStabilizedInTenBits) {
#if !defined(REAL_PLUGIN) || !defined(AEROEVAL_BIN)
    GTEST_SKIP() << "needs the real plugin and aeroeval (the whole project)";
#else
    const std::string still = AEROSTAB_SAMPLES_DIR "/aero1.jpg";
    const std::string in = ffmpeg_clip("shaky10-45.mp4", {"-loop", "1", "-framerate", "25", "-i", still, "-frames:v", "45",
                                                       "-vf", "crop=576:432:32+12*sin(n*1.7):24+9*cos(n*2.3)",
                                                       "-pix_fmt", "yuv420p10le", "-c:v", "libx264", "-preset",
                                                       "veryfast", "-crf", "16", "-color_primaries", "bt709",
                                                       "-color_trc", "bt709", "-colorspace", "bt709"});
    ASSERT_EQ(stream_field(in, "pix_fmt"), "yuv420p10le");
    const Result r = stabilize(in);
    ASSERT_EQ(r.code, 0);
    const std::string out = path("out.mp4");
    EXPECT_EQ(stream_field(out, "pix_fmt"), "yuv420p10le");
    EXPECT_EQ(stream_field(out, "profile"), "High 10");
    EXPECT_EQ(stream_field(out, "color_space,color_transfer,color_primaries"), "bt709,bt709,bt709");
    auto shake = [&](const std::string& video) {
        const Result s = run({AEROEVAL_BIN, "shake", video, "--image", still, "--no-refine", "--json", "-", "--quiet"});
        EXPECT_EQ(s.code, 0) << describe(s);
        std::smatch m;
        if (!std::regex_search(s.out, m, std::regex("\"shake_px\"\\s*:\\s*([0-9.eE+-]+)"))) return -1.0;
        return std::stod(m[1].str());
    };
    const double before = shake(in), after = shake(out);
    std::printf("[ figures  ] 10-bit clip: residual shake %.3f px in, %.3f px out\n", before, after);
    EXPECT_GT(before, 4.0);
    EXPECT_GE(after, 0.0);
    EXPECT_LT(after, 0.25 * before);
    EXPECT_LT(after, 0.5);
#endif
}

TEST_F(Damaged, Short4K) {
    const std::string in = format_clip("uhd10.mp4", "3840x2160", 10, "yuv420p", "ultrafast");
    stabilize(in);
    EXPECT_EQ(stream_field(path("out.mp4"), "width,height,pix_fmt"), "3840,2160,yuv420p");
}

// --- disk full ------------------------------------------------------------------------------

// RLIMIT_FSIZE stands in for a full disk: past it, writes fail (EFBIG).
TEST_F(Damaged, DiskFullWhileEncodingLeavesNothing) {
    const std::string in = mp4_clip(), out = path("out.mp4");
    const Result r = host(FAKE_PLUGIN, {in, "-o", out}, 64 * 1024);
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.out.find("aerohost: cannot write output '" + out + "' (temporary file '"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("File too large (av_interleaved_write_frame)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("file size limit"), std::string::npos) << r.out;
    EXPECT_EQ(count_lines_with(r.out, "\n"), 1) << "one line:\n" << r.out;
    expect_only({"out.mp4.log"});  // pass 1's log is complete; no video, no temporary file
}

TEST_F(Damaged, DiskFullAtTheLastByteLeavesNothing) {
    // The same run fits exactly in S bytes; one byte less fails in the trailer.
    const std::string in = mp4_clip();
    const Result full = host(FAKE_PLUGIN, {in, "-o", path("full.mp4")});
    ASSERT_EQ(full.code, 0) << describe(full);
    const auto size = fs::file_size(path("full.mp4"));
    fs::remove(path("full.mp4"));
    fs::remove(path("full.mp4.log"));
    const Result r = host(FAKE_PLUGIN, {in, "-o", path("out.mp4")}, size - 1);
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.out.find("aerohost: cannot write output '" + path("out.mp4") + "'"), std::string::npos) << r.out;
    EXPECT_TRUE(r.out.find("(av_write_trailer)") != std::string::npos ||
                r.out.find("(avio_flush)") != std::string::npos)
        << r.out;
    expect_only({"out.mp4.log"});
}

TEST_F(Damaged, DiskFullWritingTheLogLeavesNothing) {
    const std::string in = mp4_clip();
    // the fake plugin's log is ~100 bytes
    const Result r = host(FAKE_PLUGIN, {in, "-o", path("out.mp4")}, 50);
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.out.find("aerohost: plugin failed in end_analysis: cannot write log '" + path("out.mp4.log") +
                         "': File too large"),
              std::string::npos)
        << r.out;
    expect_only({});
#ifdef REAL_PLUGIN
    // the real plugin's (~1.4 KB for 20 frames)
    const Result rr = host(REAL_PLUGIN, {format_clip("tiny16.mp4", "16x16", 20, "yuv420p"), "-o", path("out.mp4")}, 300);
    EXPECT_EQ(rr.code, 1) << describe(rr);
    EXPECT_NE(rr.out.find("aerohost: plugin failed in end_analysis: cannot write log " + path("out.mp4.log") +
                          ": File too large"),
              std::string::npos)
        << rr.out;
    expect_only({});
#endif
}

}  // namespace
