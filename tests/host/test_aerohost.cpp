// test_aerohost.cpp — runs the real aerohost binary with the fake pass-through
// plugin on clips made at test time with the ffmpeg CLI, and checks what
// comes out (decoded back with media::VideoReader and ffprobe).
//
// Clips are made once into HOST_TEST_DIR/clips-v1 (atomically, so parallel
// ctest processes share them); each test works in its own fresh directory
// HOST_TEST_DIR/work/<Suite>.<Test>.

#include <gtest/gtest.h>

#include "aerostab_common/mask_file.hpp"

#include "aerostab_media/media.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "file_text.hpp"
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;  // exit status, or 128+signal
    std::string out, err;
};

using test_support::spawn_process;
using test_support::wait_code;

Result run(const std::vector<std::string>& args, const std::string& cwd = "") {
    static int counter = 0;
    const std::string base = std::string(HOST_TEST_DIR) + "/run-" + std::to_string(getpid()) + "-" +
                             std::to_string(counter++);
    fs::create_directories(HOST_TEST_DIR);
    pid_t pid = spawn_process(args, cwd, base + ".out", base + ".err");
    Result r;
    r.code = wait_code(pid);
    r.out = read_text(base + ".out");
    r.err = read_text(base + ".err");
    fs::remove(base + ".out");
    fs::remove(base + ".err");
    return r;
}

std::string describe(const Result& r) { return "exit " + std::to_string(r.code) + "\nstderr:\n" + r.err; }

// --- clips -------------------------------------------------------------------

std::string clip_dir() { return std::string(HOST_TEST_DIR) + "/clips-v1"; }

// Makes `name` in the clip cache with ffmpeg `args` (output appended) unless it exists.
std::string make_clip(const std::string& name, std::vector<std::string> args) {
    const std::string path = clip_dir() + "/" + name;
    if (fs::exists(path)) return path;
    fs::create_directories(clip_dir());
    const std::string ext = fs::path(name).extension().string();
    const std::string tmp = clip_dir() + "/.tmp-" + std::to_string(getpid()) + "-" + name + ext;
    std::vector<std::string> cmd = {FFMPEG_BIN, "-nostdin", "-v", "error", "-y"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    cmd.push_back(tmp);
    Result r = run(cmd);
    if (r.code != 0) {
        ADD_FAILURE() << "ffmpeg failed making " << name << ": " << r.err;
        return path;
    }
    fs::rename(tmp, path);
    return path;
}

// 3 s, 320x240, 25 fps H.264 + 48 kHz AAC sine.
std::string basic_clip() {
    return make_clip("basic.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-f", "lavfi", "-i",
                                   "sine=frequency=440:sample_rate=48000", "-t", "3", "-c:v", "libx264", "-preset",
                                   "veryfast", "-pix_fmt", "yuv420p", "-c:a", "aac", "-b:a", "64k"});
}

// 641x481 (odd), H.264 High 4:4:4 (4:2:0 cannot code odd sizes), with audio.
std::string odd_clip() {
    return make_clip("odd641x481.mp4",
                     {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-f", "lavfi", "-i",
                      "sine=frequency=300:sample_rate=44100", "-t", "1.2", "-vf", "scale=641:481,format=yuv444p",
                      "-c:v", "libx264", "-preset", "veryfast", "-c:a", "aac", "-b:a", "64k"});
}

// Variable frame rate: 25 fps for 1 s, then 10 fps with one longer gap.
std::string vfr_clip() {
    return make_clip("vfr.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-t", "3", "-vf",
                                 "setpts='if(lt(N,25),N/25,1+(N-25)/10+if(gte(N,40),0.37,0))/TB'", "-fps_mode",
                                 "passthrough", "-c:v", "libx264", "-preset", "veryfast"});
}

// 10-bit 4:2:2 H.264 in Matroska.
std::string hi10_clip() {
    return make_clip("hi10-422.mkv", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-t", "1", "-pix_fmt",
                                      "yuv422p10le", "-c:v", "libx264", "-preset", "veryfast"});
}

// 10-bit 4:2:0 H.264 (High 10) tagged BT.709, with audio.
std::string hi10_420_clip() {
    return make_clip("hi10-420.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-f", "lavfi", "-i",
                                      "sine=frequency=440:sample_rate=48000", "-t", "1.2", "-pix_fmt", "yuv420p10le",
                                      "-c:v", "libx264", "-preset", "veryfast", "-color_primaries", "bt709",
                                      "-color_trc", "bt709", "-colorspace", "bt709", "-c:a", "aac", "-b:a", "64k"});
}

// Full ("JPEG") range 4:2:0, as yuvj420p.
std::string full_range_clip() {
    return make_clip("yuvj420p.mp4", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-t", "1", "-pix_fmt",
                                      "yuvj420p", "-c:v", "libx264", "-preset", "veryfast"});
}

// basic.mp4 remuxed with a 90 degree display matrix.
std::string rotated_clip() {
    const std::string src = basic_clip();
    return make_clip("rotated.mp4", {"-i", src, "-c", "copy", "-metadata:s:v:0", "rotate=90"});
}

// H.264 + PCM audio in QuickTime (PCM has no place in mp4 with FFmpeg 5.1).
std::string pcm_mov_clip() {
    return make_clip("pcm.mov", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-f", "lavfi", "-i",
                                 "sine=frequency=440:sample_rate=48000", "-t", "1", "-c:v", "libx264", "-preset",
                                 "veryfast", "-c:a", "pcm_s16le"});
}

std::string audio_only_clip() {
    return make_clip("audio-only.m4a", {"-f", "lavfi", "-i", "sine=frequency=440:sample_rate=48000", "-t", "1",
                                        "-c:a", "aac", "-b:a", "64k"});
}

std::string png_image() {
    return make_clip("image.png", {"-f", "lavfi", "-i", "testsrc2=size=320x240", "-frames:v", "1"});
}

// MPEG-TS with 25 fps H.264; `corrupt_ts_clip` overwrites a stretch in the middle.
std::string ts_clip() {
    return make_clip("clean.ts", {"-f", "lavfi", "-i", "testsrc2=size=320x240:rate=25", "-t", "3", "-c:v",
                                  "libx264", "-preset", "veryfast", "-g", "25"});
}

std::string corrupt_ts_clip() {
    const std::string path = clip_dir() + "/corrupt.ts";
    if (fs::exists(path)) return path;
    std::string data = read_text(ts_clip());
    std::mt19937 rng(1234);
    // Garble 40 KB in the middle (leave the TS sync bytes alone half of the time).
    for (size_t i = data.size() / 3; i < data.size() / 3 + 40000 && i < data.size(); ++i)
        if (i % 188 != 0 || (rng() & 1)) data[i] = char(rng());
    const std::string tmp = path + ".tmp-" + std::to_string(getpid());
    std::ofstream(tmp, std::ios::binary) << data;
    fs::rename(tmp, path);
    return path;
}

// --- decoding outputs -----------------------------------------------------------

struct Decoded {
    media::VideoInfo info;
    std::vector<media::Frame> frames;  // only those asked for keep pixels
    std::vector<int64_t> pts;
};

Decoded decode(const std::string& path, const std::vector<int64_t>& keep = {}) {
    Decoded d;
    media::VideoReader r(path, media::PixelFormat::BGR24);
    d.info = r.info();
    media::Frame f;
    int64_t i = 0;
    while (r.read(f)) {
        d.pts.push_back(f.pts);
        for (int64_t k : keep)
            if (k == i) d.frames.push_back(f);
        ++i;
    }
    return d;
}

std::string ffprobe(const std::vector<std::string>& args) {
    std::vector<std::string> cmd = {FFPROBE_BIN, "-v", "error"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    Result r = run(cmd);
    EXPECT_EQ(r.code, 0) << r.err;
    std::string s = r.out;
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
}

// Number of audio packets of the first audio stream ("" if none).
std::string audio_packets(const std::string& path) {
    return ffprobe({"-select_streams", "a:0", "-count_packets", "-show_entries", "stream=nb_read_packets", "-of",
                    "csv=p=0", path});
}

std::string audio_codec(const std::string& path) {
    return ffprobe({"-select_streams", "a:0", "-show_entries", "stream=codec_name", "-of", "csv=p=0", path});
}

double psnr(const media::Frame& a, const media::Frame& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.width != b.width || a.height != b.height) return 0;
    double se = 0;
    size_t n = 0;
    for (int y = 0; y < a.height; ++y) {
        const uint8_t* pa = a.data.data() + size_t(y) * a.stride;
        const uint8_t* pb = b.data.data() + size_t(y) * b.stride;
        for (int x = 0; x < a.width * 3; ++x) {
            const double d = double(pa[x]) - double(pb[x]);
            se += d * d;
            ++n;
        }
    }
    const double mse = se / double(n);
    return mse <= 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

// Every output pts equals the input pts (as times: the muxer may choose another time base).
void expect_same_timestamps(const Decoded& in, const Decoded& out) {
    ASSERT_EQ(in.pts.size(), out.pts.size());
    const double tb_in = in.info.time_base.value(), tb_out = out.info.time_base.value();
    const double tol = 0.5 * std::max(tb_in, tb_out) + 1e-9;
    for (size_t i = 0; i < in.pts.size(); ++i)
        ASSERT_NEAR(in.pts[i] * tb_in, out.pts[i] * tb_out, tol) << "frame " << i;
}

// --- fixture --------------------------------------------------------------------

class Host : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = std::string(HOST_TEST_DIR) + "/work/" + t->test_suite_name() + "." + t->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }

    std::string path(const std::string& name) const { return dir_ + "/" + name; }

    Result host(std::vector<std::string> args, const std::string& plugin = FAKE_PLUGIN) {
        std::vector<std::string> cmd = {AEROHOST_BIN, "-q", "-f", plugin};
        cmd.insert(cmd.end(), args.begin(), args.end());
        return run(cmd, dir_);
    }

    // Names in the work dir (no leftovers: temp files start with '.').
    std::vector<std::string> listing() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    void expect_no_output(const std::vector<std::string>& allowed = {}) const {
        for (const auto& n : listing()) {
            bool ok = std::find(allowed.begin(), allowed.end(), n) != allowed.end();
            EXPECT_TRUE(ok) << "left behind in the work dir: " << n;
        }
    }

    // A failed run: exit code, "aerohost: " + `needle` on stderr, nothing left in the dir.
    void expect_failure(const Result& r, int code, const std::string& needle,
                        const std::vector<std::string>& allowed = {}) const {
        EXPECT_EQ(r.code, code) << describe(r);
        EXPECT_NE(r.err.find("aerohost: "), std::string::npos) << describe(r);
        EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in\n" << r.err;
        expect_no_output(allowed);
    }

    std::string dir_;
};

// Pass-through of `in` to `out` (in the work dir); checks the common guarantees.
void check_passthrough(const std::string& in, const std::string& out, bool audio) {
    Decoded a = decode(in), b = decode(out);
    EXPECT_EQ(b.info.width, a.info.width);
    EXPECT_EQ(b.info.height, a.info.height);
    EXPECT_EQ(b.pts.size(), a.pts.size()) << "frame count";
    expect_same_timestamps(a, b);
    if (audio) {
        EXPECT_EQ(audio_codec(out), audio_codec(in));
        EXPECT_EQ(audio_packets(out), audio_packets(in));
        EXPECT_FALSE(audio_packets(out).empty());
    }
}

// --- CLI basics -------------------------------------------------------------------

TEST_F(Host, HelpExitsZeroAndNamesDefaults) {
    Result r = run({AEROHOST_BIN, "-h"});
    EXPECT_EQ(r.code, 0) << describe(r);
    EXPECT_NE(r.out.find("Usage: aerohost -f PLUGIN.so IN"), std::string::npos);
    EXPECT_NE(r.out.find("default 18"), std::string::npos);
    EXPECT_NE(r.out.find("default medium"), std::string::npos);
    EXPECT_NE(r.out.find("[stats] pass=P stage=NAME frames=N ms_per_frame=X.XXX"), std::string::npos);
    EXPECT_NE(r.out.find("--packed"), std::string::npos);
}

TEST_F(Host, NoArgumentsIsUsageError) {
    Result r = run({AEROHOST_BIN}, dir_);
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_NE(r.err.find("aerohost: no plugin given"), std::string::npos) << r.err;
    Result r2 = host({});
    EXPECT_EQ(r2.code, 2) << describe(r2);
    EXPECT_NE(r2.err.find("no input video given"), std::string::npos) << r2.err;
    expect_no_output();
}

TEST_F(Host, UnknownOptionAndBadCrfPresetAreUsageErrors) {
    const std::string in = basic_clip();
    expect_failure(host({in, "--frobnicate"}), 2, "unknown option '--frobnicate'");
    expect_failure(host({in, "--crf", "77", "-o", path("o.mp4")}), 2, "--crf must be an integer 0..51");
    expect_failure(host({in, "--preset", "warp", "-o", path("o.mp4")}), 2, "unknown --preset 'warp'");
    expect_failure(host({in, "--pass", "3", "-o", path("o.mp4")}), 2, "--pass must be 1, 2 or both");
    expect_failure(host({in, "-o", path("o.unknownext")}), 2, "cannot tell an H.264-capable container format");
    expect_failure(host({in, "-o", path("o.webm")}), 2, "cannot tell an H.264-capable container format");
    expect_failure(host({in, "--stats=0", "-o", path("o.mp4")}), 2, "--stats takes no value, got '--stats=0'");
    expect_failure(host({in, "--packed=yes", "-o", path("o.mp4")}), 2, "--packed takes no value");
}

TEST_F(Host, ListParamsPrintsTable) {
    Result r = run({AEROHOST_BIN, "-f", FAKE_PLUGIN, "--list-params"});
    EXPECT_EQ(r.code, 0) << describe(r);
    EXPECT_NE(r.out.find("fake-plugin 1.0"), std::string::npos) << r.out;
    for (const char* s : {"NAME", "TYPE", "DEFAULT", "RANGE/CHOICES", "HELP", "range", "0..10",
                          "an integer that must be 0..10", "invert", "bool", "log", "string"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing in\n" << r.out;
}

// --- pass-through outcomes ------------------------------------------------------------

TEST_F(Host, PassThroughKeepsFramesSizeRateTimestampsAudio) {
    const std::string in = basic_clip(), out = path("out.mp4");
    Result r = host({in, "-o", out});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);
    Decoded a = decode(in), b = decode(out);
    EXPECT_EQ(a.pts.size(), 75u);
    EXPECT_EQ(b.info.frame_rate.num * a.info.frame_rate.den, a.info.frame_rate.num * b.info.frame_rate.den)
        << b.info.frame_rate.num << "/" << b.info.frame_rate.den;
    EXPECT_TRUE(b.info.has_audio);
    EXPECT_NEAR(b.info.duration, a.info.duration, 0.05);
    // The fake plugin's log records what pass 1 saw.
    const std::string log = read_text(out + ".log");
    EXPECT_NE(log.find("frames 75\n"), std::string::npos) << log;
    EXPECT_NE(log.find("size 320x240\n"), std::string::npos) << log;
    EXPECT_NE(log.find("fps 25/1\n"), std::string::npos) << log;
    EXPECT_NE(log.find("first_ts 0.000000\nlast_ts 2.960000"), std::string::npos) << log;
    expect_no_output({"out.mp4", "out.mp4.log"});
}

TEST_F(Host, PassThroughPixelsAreClose) {
    const std::string in = basic_clip(), out = path("out.mp4");
    Result r = host({in, "-o", out});
    ASSERT_EQ(r.code, 0) << describe(r);
    Decoded a = decode(in, {0, 37, 74}), b = decode(out, {0, 37, 74});
    ASSERT_EQ(a.frames.size(), 3u);
    ASSERT_EQ(b.frames.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        const double p = psnr(a.frames[i], b.frames[i]);
        EXPECT_GT(p, 35.0) << "frame " << a.frames[i].index;
    }
}

TEST_F(Host, RenderedPixelsComeFromThePlugin) {
    const std::string in = basic_clip(), out = path("neg.mp4");
    Result r = host({in, "-o", out, "-p", "invert=1", "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    Decoded a = decode(in, {10}), b = decode(out, {10});
    ASSERT_EQ(a.frames.size(), 1u);
    ASSERT_EQ(b.frames.size(), 1u);
    media::Frame neg = a.frames[0];
    for (auto& v : neg.data) v = uint8_t(255 - v);
    EXPECT_GT(psnr(neg, b.frames[0]), 30.0);
    EXPECT_LT(psnr(a.frames[0], b.frames[0]), 15.0);
}

TEST_F(Host, OddSize641x481KeepsSizeAndFrames) {
    const std::string in = odd_clip(), out = path("odd.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);
    Decoded b = decode(out, {5}), a = decode(in, {5});
    EXPECT_EQ(b.info.width, 641);
    EXPECT_EQ(b.info.height, 481);
    EXPECT_EQ(b.pts.size(), 30u);
    ASSERT_EQ(a.frames.size(), 1u);
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_GT(psnr(a.frames[0], b.frames[0]), 35.0);
    EXPECT_EQ(ffprobe({"-select_streams", "v:0", "-show_entries", "stream=pix_fmt", "-of", "csv=p=0", out}),
              "yuv444p");
}

// The fake plugin's log says which pixel format, range and siting the host chose.
std::string log_field(const std::string& log, const std::string& key) {
    std::istringstream ss(read_text(log));
    std::string line;
    while (std::getline(ss, line))
        if (line.compare(0, key.size() + 1, key + " ") == 0) return line.substr(key.size() + 1);
    return "";
}

std::string stream_fields(const std::string& file, const std::string& fields) {
    return ffprobe({"-select_streams", "v:0", "-show_entries", "stream=" + fields, "-of", "csv=p=0", file});
}

// Planar sources go through in their own format: 10-bit 4:2:2 stays 10-bit 4:2:2.
TEST_F(Host, TenBit422SourceKeepsItsFormat) {
    const std::string in = hi10_clip(), out = path("hi10.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, false);
    Decoded a = decode(in, {12}), b = decode(out, {12});
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_GT(psnr(a.frames[0], b.frames[0]), 38.0);  // no chroma halving, no conversion
    EXPECT_EQ(stream_fields(out, "pix_fmt"), "yuv422p10le");
    EXPECT_EQ(log_field(out + ".log", "pixfmt"), "7");  // AEROSTAB_PIX_YUV422P10
}

TEST_F(Host, TenBit420SourceStaysTenBitWithItsColourTags) {
    const std::string in = hi10_420_clip(), out = path("hi10-420.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);
    EXPECT_EQ(stream_fields(out, "pix_fmt,profile"), "High 10,yuv420p10le");
    EXPECT_EQ(stream_fields(out, "color_range,color_space,color_transfer,color_primaries"),
              stream_fields(in, "color_range,color_space,color_transfer,color_primaries"));
    EXPECT_EQ(stream_fields(out, "color_space"), "bt709");
    EXPECT_EQ(log_field(out + ".log", "pixfmt"), "6");  // AEROSTAB_PIX_YUV420P10
    EXPECT_EQ(log_field(out + ".log", "range"), "0");   // limited
    Decoded a = decode(in, {7}), b = decode(out, {7});
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_GT(psnr(a.frames[0], b.frames[0]), 38.0);
    // The plugin's output really is what is encoded: its negative comes out.
    Result n = host({in, "-o", path("neg.mp4"), "-p", "invert=1", "--preset", "veryfast"});
    ASSERT_EQ(n.code, 0) << describe(n);
    Decoded c = decode(path("neg.mp4"), {7});
    media::Frame neg = a.frames[0];
    for (auto& v : neg.data) v = uint8_t(255 - v);
    EXPECT_GT(psnr(neg, c.frames[0]), 30.0);
}

TEST_F(Host, FullRangeSourceStaysFullRange) {
    const std::string in = full_range_clip(), out = path("full.mp4");
    ASSERT_EQ(stream_fields(in, "pix_fmt"), "yuvj420p");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, false);
    EXPECT_EQ(log_field(out + ".log", "pixfmt"), "3");  // AEROSTAB_PIX_YUV420P
    EXPECT_EQ(log_field(out + ".log", "range"), "1");   // full
    EXPECT_EQ(stream_fields(out, "color_range"), "pc");
    Decoded a = decode(in, {9}), b = decode(out, {9});
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_GT(psnr(a.frames[0], b.frames[0]), 38.0);
}

// --packed: the BGR round trip of older plugins, 8-bit 4:2:0 out.
TEST_F(Host, PackedOptionConvertsToBgrAndBack) {
    const std::string in = hi10_420_clip(), out = path("packed.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast", "--packed"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);
    EXPECT_EQ(log_field(out + ".log", "pixfmt"), "1");  // AEROSTAB_PIX_BGR24
    EXPECT_EQ(stream_fields(out, "pix_fmt"), "yuv420p");
}

// --stats: one line per stage and pass, in the form a benchmark script parses;
// the plugin's own stages (stage_times) follow the host's.
TEST_F(Host, StatsLinesParse) {
    const std::string in = basic_clip();
    for (const bool packed : {false, true}) {
        std::vector<std::string> args = {in, "-o", path("stats.mp4"), "--preset", "ultrafast", "--stats"};
        if (packed) args.push_back("--packed");
        Result r = host(args);
        ASSERT_EQ(r.code, 0) << describe(r);
        std::istringstream ss(r.err);
        std::string line;
        std::vector<std::string> seen;
        double convert_ms = -1;
        const std::regex re(R"(\[stats\] pass=([12]) stage=([A-Za-z_][A-Za-z0-9_]*) frames=([0-9]+) ms_per_frame=([0-9]+\.[0-9]{3}))");
        while (std::getline(ss, line)) {
            if (line.rfind("[stats]", 0) != 0) continue;
            std::smatch m;
            ASSERT_TRUE(std::regex_match(line, m, re)) << "unparsable: " << line;
            EXPECT_EQ(m[3].str(), "75") << line;
            seen.push_back(m[1].str() + ":" + m[2].str());
            if (m[2] == "convert" && m[1] == "2") convert_ms = std::stod(m[4].str());
            if (m[2] == "fake_look" || m[2] == "fake_copy") {
                EXPECT_EQ(m[4].str(), "0.500") << line;
            }
        }
        const std::vector<std::string> want = {"1:decode", "1:convert", "1:plugin", "1:fake_look", "2:decode",
                                               "2:convert", "2:plugin",  "2:encode", "2:fake_copy"};
        EXPECT_EQ(seen, want) << r.err;
        if (packed) {
            EXPECT_GT(convert_ms, 0.0) << "BGR both ways costs something";
        } else {
            EXPECT_EQ(convert_ms, 0.0) << "yuv420p goes through without conversion";
        }
    }
    // Without --stats: no such lines.
    Result q = host({in, "-o", path("quiet.mp4"), "--preset", "ultrafast"});
    ASSERT_EQ(q.code, 0) << describe(q);
    EXPECT_EQ(q.err.find("[stats]"), std::string::npos) << q.err;
}

TEST_F(Host, VariableFrameRateTimestampsKept) {
    const std::string in = vfr_clip(), out = path("vfr.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    Decoded a = decode(in), b = decode(out);
    ASSERT_EQ(a.pts.size(), 42u);
    // really VFR: at least three different frame intervals
    std::vector<int64_t> gaps;
    for (size_t i = 1; i < a.pts.size(); ++i) gaps.push_back(a.pts[i] - a.pts[i - 1]);
    std::sort(gaps.begin(), gaps.end());
    gaps.erase(std::unique(gaps.begin(), gaps.end()), gaps.end());
    EXPECT_GE(gaps.size(), 3u);
    check_passthrough(in, out, false);
    EXPECT_NEAR(b.info.frame_rate.value(), a.info.frame_rate.value(), 0.02 * a.info.frame_rate.value());
}

TEST_F(Host, RotationMetadataKept) {
    const std::string in = rotated_clip(), out = path("rot.mp4");
    Decoded a = decode(in);
    ASSERT_TRUE(a.info.has_display_matrix);
    ASSERT_NE(a.info.rotation, 0.0);
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);
    Decoded b = decode(out);
    EXPECT_TRUE(b.info.has_display_matrix);
    EXPECT_EQ(b.info.rotation, a.info.rotation);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(b.info.display_matrix[i], a.info.display_matrix[i]) << i;
    // the plugin got the coded (un-rotated) frames
    EXPECT_EQ(b.info.width, 320);
    EXPECT_EQ(b.info.height, 240);
    EXPECT_EQ(ffprobe({"-select_streams", "v:0", "-show_entries", "stream_side_data=rotation", "-of", "csv=p=0", out}),
              ffprobe({"-select_streams", "v:0", "-show_entries", "stream_side_data=rotation", "-of", "csv=p=0", in}));
}

TEST_F(Host, MatroskaOutputIsGuessedFromTheName) {
    const std::string in = basic_clip(), out = path("out.mkv");
    Result r = host({in, "-o", out, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(ffprobe({"-show_entries", "format=format_name", "-of", "default=nw=1:nk=1", out}), "matroska,webm");
    // Matroska cannot store negative timestamps: the input's AAC starts at
    // -1024/48000 s (encoder priming), so the muxer shifts every stream by
    // that much. Frame count, audio packets and the pts *intervals* are kept.
    Decoded a = decode(in), b = decode(out);
    ASSERT_EQ(a.pts.size(), b.pts.size());
    const double ta = a.info.time_base.value(), tb = b.info.time_base.value();
    for (size_t i = 0; i < a.pts.size(); ++i)
        ASSERT_NEAR((a.pts[i] - a.pts[0]) * ta, (b.pts[i] - b.pts[0]) * tb, 0.0011) << "frame " << i;
    EXPECT_NEAR(b.pts[0] * tb, 1024.0 / 48000.0, 0.0011);
    EXPECT_EQ(audio_packets(out), audio_packets(in));
}

TEST_F(Host, DefaultOutputAndLogNames) {
    const std::string in = basic_clip();
    Result r = host({in, "--preset", "veryfast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    expect_no_output({"basic.stab.mp4", "basic.stab.mp4.log"});
    EXPECT_TRUE(fs::exists(path("basic.stab.mp4")));
    EXPECT_NE(read_text(path("basic.stab.mp4.log")).find("frames 75"), std::string::npos);
}

TEST_F(Host, SeparatePassesMeetThroughTheLog) {
    const std::string in = path("clip.mp4");
    fs::copy_file(basic_clip(), in);
    Result r1 = host({in, "--pass", "1", "-o", path("never.mp4")});
    ASSERT_EQ(r1.code, 0) << describe(r1);
    // pass 1 writes the log (default: IN.aerostab.log), no video
    expect_no_output({"clip.mp4", "clip.mp4.aerostab.log"});
    EXPECT_NE(read_text(in + ".aerostab.log").find("frames 75\n"), std::string::npos);
    Result r2 = host({in, "--pass", "2", "-o", path("out.mp4"), "--preset", "veryfast"});
    ASSERT_EQ(r2.code, 0) << describe(r2);
    check_passthrough(in, path("out.mp4"), true);
    // explicit --log for both
    Result r3 = host({in, "--pass", "1", "--log", path("x.log")});
    ASSERT_EQ(r3.code, 0) << describe(r3);
    Result r4 = host({in, "--pass=2", "--log=" + path("x.log"), "-o", path("out2.mp4"), "--preset", "ultrafast"});
    ASSERT_EQ(r4.code, 0) << describe(r4);
    expect_no_output({"clip.mp4", "clip.mp4.aerostab.log", "out.mp4", "x.log", "out2.mp4"});
}

TEST_F(Host, PassTwoWithoutLogFails) {
    const std::string in = basic_clip();
    expect_failure(host({in, "--pass", "2", "--log", path("missing.log"), "-o", path("out.mp4")}), 1,
                   "missing.log' does not exist");
}

TEST_F(Host, PassTwoWithLogOfAnotherClipFailsInThePlugin) {
    Result r1 = host({basic_clip(), "--pass", "1", "--log", path("a.log")});
    ASSERT_EQ(r1.code, 0) << describe(r1);
    expect_failure(host({odd_clip(), "--pass", "2", "--log", path("a.log"), "-o", path("out.mp4")}), 1,
                   "plugin failed in begin_render", {"a.log"});
}

TEST_F(Host, CorruptPacketsAreSkipped) {
    const std::string in = corrupt_ts_clip(), out = path("out.mp4");
    Result r = run({AEROHOST_BIN, "-f", FAKE_PLUGIN, in, "-o", out, "--preset", "ultrafast"}, dir_);
    ASSERT_EQ(r.code, 0) << describe(r);
    Decoded b = decode(out);
    EXPECT_GT(b.pts.size(), 30u);
    EXPECT_LE(b.pts.size(), 75u);
    // Which packets the decoder reports as broken (rather than concealing them) depends on frame-thread
    // timing, so accept either aerohost's own warning or libav's report of the damage.
    EXPECT_TRUE(r.err.find("warning") != std::string::npos || r.err.find("error while decoding") != std::string::npos)
        << "expected decode warnings:\n" << r.err;
}

TEST_F(Host, PluginFailureMidRenderLeavesNoOutput) {
    const std::string in = basic_clip();
    expect_failure(host({in, "-o", path("out.mp4"), "-p", "fail_render_at=40"}), 1,
                   "plugin failed in render_frame (frame 40): failing at frame 40 as asked", {"out.mp4.log"});
}

TEST_F(Host, SigtermRemovesTheTemporaryFile) {
    const std::string in = basic_clip();
    const std::string out_file = path("spawn.out"), err_file = path("spawn.err");
    pid_t pid = spawn_process({AEROHOST_BIN, "-q", "-f", FAKE_PLUGIN, in, "-o", path("out.mp4"), "--preset", "placebo"},
                      dir_, out_file, err_file);
    // wait for pass 2's temporary output to appear
    bool seen = false;
    for (int i = 0; i < 2000 && !seen; ++i) {
        for (const auto& n : listing())
            if (n.find(".tmp-") != std::string::npos) seen = true;
        if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, SIGTERM);
    const int code = wait_code(pid);
    if (!seen) GTEST_SKIP() << "aerohost finished before the signal could be sent";
    EXPECT_EQ(code, 128 + SIGTERM) << read_text(err_file);
    EXPECT_NE(read_text(err_file).find("aerohost: interrupted"), std::string::npos) << read_text(err_file);
    fs::remove(out_file);
    fs::remove(err_file);
    expect_no_output({"out.mp4.log"});
}

TEST_F(Host, PcmAudioIntoMp4FailsBeforePassOneButMkvWorks) {
    const std::string in = pcm_mov_clip();
    // refused up front: no log written, no output
    expect_failure(host({in, "-o", path("out.mp4")}), 1, "audio codec pcm_s16le");
    Result r = host({in, "-o", path("out.mkv"), "--preset", "ultrafast"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(audio_codec(path("out.mkv")), "pcm_s16le");
    EXPECT_EQ(audio_packets(path("out.mkv")), audio_packets(in));
    EXPECT_EQ(decode(path("out.mkv")).pts.size(), 25u);
}

// --- bad inputs ---------------------------------------------------------------------

TEST_F(Host, MissingInput) {
    expect_failure(host({path("nope.mp4"), "-o", path("out.mp4")}), 1, "nope.mp4' does not exist");
}

TEST_F(Host, ZeroByteInput) {
    std::ofstream(path("empty.mp4")).close();
    expect_failure(host({path("empty.mp4"), "-o", path("out.mp4")}), 1, "empty.mp4' is empty", {"empty.mp4"});
}

TEST_F(Host, RandomBytesInput) {
    std::mt19937 rng(42);
    std::string junk(200000, '\0');
    for (auto& c : junk) c = char(rng());
    std::ofstream(path("junk.mp4"), std::ios::binary) << junk;
    Result r = host({path("junk.mp4"), "-o", path("out.mp4")});
    expect_failure(r, 1, "junk.mp4", {"junk.mp4"});
}

TEST_F(Host, AudioOnlyInput) {
    expect_failure(host({audio_only_clip(), "-o", path("out.mp4")}), 1, "no video stream in");
}

TEST_F(Host, StillImageInputIsRejected) {
    // libavformat reads a PNG as a one-frame video; aerohost refuses it.
    expect_failure(host({png_image(), "-o", path("out.mp4")}), 1, "is a still image");
}

TEST_F(Host, DirectoryInput) {
    fs::create_directories(path("adir"));
    expect_failure(host({path("adir"), "-o", path("out.mp4")}), 1, "is a directory", {"adir"});
}

// --- bad plugins --------------------------------------------------------------------

TEST_F(Host, MissingPlugin) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4")}, path("nothere.so")), 1,
                   "cannot load plugin '" + path("nothere.so") + "'");
}

TEST_F(Host, NotALibraryPlugin) {
    std::ofstream f(path("text.so"));
    for (int i = 0; i < 100; ++i) f << "this is a text file, not an ELF shared object\n";
    f.close();
    Result r = host({basic_clip(), "-o", path("out.mp4")}, path("text.so"));
    expect_failure(r, 1, "cannot load plugin", {"text.so"});
    EXPECT_NE(r.err.find("invalid ELF header"), std::string::npos) << r.err;  // the dlerror text
}

TEST_F(Host, PluginOfAnotherAbiVersion) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4")}, FAKE_PLUGIN_ABI99), 1,
                   "has ABI version 99, aerohost needs 1");
}

TEST_F(Host, PluginEntryReturnsNull) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4")}, FAKE_PLUGIN_NULL), 1,
                   "built for different ABI versions");
}

TEST_F(Host, ListParamsOfBadPluginFails) {
    Result r = run({AEROHOST_BIN, "-f", FAKE_PLUGIN_ABI99, "--list-params"});
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.err.find("ABI version 99"), std::string::npos) << r.err;
}

// --- bad parameters -----------------------------------------------------------------

TEST_F(Host, UnknownParameter) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4"), "-p", "bogus=1"}), 2,
                   "-p bogus=1: unknown parameter 'bogus'");
}

TEST_F(Host, OutOfRangeParameter) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4"), "-p", "range=11"}), 2,
                   "-p range=11: range: 11 is out of range 0..10");
}

TEST_F(Host, MalformedParameter) {
    expect_failure(host({basic_clip(), "-o", path("out.mp4"), "-p", "range"}), 2, "-p needs name=value");
}

// --- bad outputs --------------------------------------------------------------------

TEST_F(Host, OutputInMissingDirectory) {
    expect_failure(host({basic_clip(), "-o", path("no/such/dir/out.mp4")}), 1, "does not exist");
}

TEST_F(Host, UnwritableOutput) {
    // Tests run as root, so chmod would not stop us: /proc refuses new files.
    Result r = host({basic_clip(), "-o", "/proc/aerohost-test-out.mp4", "--log", path("x.log")});
    expect_failure(r, 1, "cannot write output '/proc/aerohost-test-out.mp4'");
    EXPECT_FALSE(fs::exists("/proc/aerohost-test-out.mp4"));
}

TEST_F(Host, OutputIsTheInput) {
    const std::string in = path("clip.mp4");
    fs::copy_file(basic_clip(), in);
    const auto size = fs::file_size(in);
    expect_failure(host({in, "-o", in}), 2, "is the input file", {"clip.mp4"});
    EXPECT_EQ(fs::file_size(in), size);
}

TEST_F(Host, OutputIsADirectory) {
    fs::create_directories(path("d.mp4"));
    expect_failure(host({basic_clip(), "-o", path("d.mp4")}), 2, "is a directory", {"d.mp4"});
}

// --- the real plugin (only when the whole project is built) ----------------------------

TEST_F(Host, RealPluginRunsBothPasses) {
#ifndef REAL_PLUGIN
    GTEST_SKIP() << "aerostab_plugin is not part of this build";
#else
    Result l = run({AEROHOST_BIN, "-f", REAL_PLUGIN, "--list-params"});
    ASSERT_EQ(l.code, 0) << describe(l);
    // The common few by default, every group with "all".
    for (const char* s : {"log", "smoothing", "zoom", "border", "detect ", "--list-params all"})
        EXPECT_NE(l.out.find(s), std::string::npos) << s << " missing in\n" << l.out;
    EXPECT_EQ(l.out.find("detect_k"), std::string::npos) << l.out;
    Result all = run({AEROHOST_BIN, "-f", REAL_PLUGIN, "--list-params", "all"});
    ASSERT_EQ(all.code, 0) << describe(all);
    for (const char* s : {"[common]", "[analysis]", "[motion]", "[objects]", "[tracks]", "[render]", "detect_k", "track_accel"})
        EXPECT_NE(all.out.find(s), std::string::npos) << s << " missing in\n" << all.out;
    const std::string in = basic_clip(), out = path("real.mp4");
    Result r = host({in, "-o", out, "--preset", "veryfast"}, REAL_PLUGIN);
    ASSERT_EQ(r.code, 0) << describe(r);
    check_passthrough(in, out, true);  // frames, size, timestamps, audio (the pixels are the plugin's)
    EXPECT_TRUE(fs::exists(out + ".log"));
    expect_failure(host({in, "-o", path("x.mp4"), "-p", "bogus=1"}, REAL_PLUGIN), 2, "-p bogus=1", {"real.mp4", "real.mp4.log"});
#endif
}

// border=fill holds frames back (the queued render_push/render_pull): every frame
// still comes out, with its own timestamp (variable frame rate too) and the audio,
// and --mask writes one validity mask per frame.
TEST_F(Host, RealPluginBorderFillKeepsEveryFrameTimestampAndAudio) {
#ifndef REAL_PLUGIN
    GTEST_SKIP() << "aerostab_plugin is not part of this build";
#else
    for (const bool vfr : {false, true}) {
        const std::string in = vfr ? vfr_clip() : basic_clip(), out = path(vfr ? "fill-vfr.mp4" : "fill.mp4");
        const std::string mask = out + ".mask";
        Result r = host({in, "-o", out, "--preset", "ultrafast", "-p", "border=fill", "-p", "zoom=1", "-p",
                         "detect=none", "--mask", mask},
                        REAL_PLUGIN);
        ASSERT_EQ(r.code, 0) << describe(r);
        check_passthrough(in, out, !vfr);  // frame count, timestamps, audio
        aerostab_common::MaskFileReader masks(mask);
        ASSERT_EQ(masks.error(), "");
        EXPECT_EQ(masks.width(), 320);
        int64_t index = -1, n = 0;
        std::vector<uint8_t> m;
        while (masks.next(index, m)) {
            EXPECT_EQ(index, n++);
            EXPECT_EQ(m.size(), 320u * 240u);
            EXPECT_EQ(std::count_if(m.begin(), m.end(), [](uint8_t v) { return v > 2; }), 0);
        }
        EXPECT_EQ(masks.error(), "");
        EXPECT_EQ(n, int64_t(decode(in).pts.size()));
    }
    expect_failure(host({basic_clip(), "-o", path("x.mp4"), "-p", "fill_fallback=mirror"}, REAL_PLUGIN), 2,
                   "fill_fallback",
                   {"fill.mp4", "fill.mp4.log", "fill.mp4.mask", "fill-vfr.mp4", "fill-vfr.mp4.log", "fill-vfr.mp4.mask"});
#endif
}

// --- media library directly -----------------------------------------------------------

TEST_F(Host, MediaWriterRejectsNonIncreasingPts) {
    media::WriterOptions o;
    o.width = 64;
    o.height = 48;
    o.preset = "ultrafast";
    media::VideoWriter w(path("w.mp4"), o);
    std::vector<uint8_t> px(64 * 48 * 3, 128);
    w.write(px.data(), 64 * 3, 0);
    w.write(px.data(), 64 * 3, 1);
    EXPECT_THROW(w.write(px.data(), 64 * 3, 1), media::Error);
    w.write(px.data(), 64 * 3, 2);
    w.finish();
    Decoded d = decode(path("w.mp4"));
    EXPECT_EQ(d.pts.size(), 3u);
}

TEST_F(Host, MediaReaderMessages) {
    try {
        media::VideoReader r(audio_only_clip(), media::PixelFormat::BGR24);
        FAIL() << "no exception";
    } catch (const media::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no video stream in '"), std::string::npos) << e.what();
    }
    try {
        media::VideoReader r(path("missing.mkv"), media::PixelFormat::RGBA32);
        FAIL() << "no exception";
    } catch (const media::Error& e) {
        EXPECT_NE(std::string(e.what()).find("avformat_open_input"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("missing.mkv"), std::string::npos) << e.what();
    }
    media::VideoReader r(basic_clip(), media::PixelFormat::RGBA32);
    EXPECT_EQ(r.info().frame_count, 75);
    EXPECT_TRUE(r.info().has_audio);
    EXPECT_FALSE(r.info().still_image);
    media::Frame f;
    ASSERT_TRUE(r.read(f));
    EXPECT_EQ(f.stride, 320 * 4);
    EXPECT_EQ(f.data[3], 255);  // opaque alpha
}

// GRAY8 (aeroeval's PSNR input): an 8-bit YUV source gives its decoded Y plane
// unchanged, the same samples as the planar YUV420P reading; a 10-bit one is
// converted by swscale, and says so.
TEST_F(Host, MediaLumaIsTheYPlaneAsStored) {
    media::VideoReader luma(basic_clip(), media::PixelFormat::GRAY8);
    media::VideoReader planar(basic_clip(), media::PixelFormat::BGR24, {media::PixelFormat::YUV420P});
    ASSERT_EQ(planar.format(), media::PixelFormat::YUV420P);
    EXPECT_EQ(luma.format(), media::PixelFormat::GRAY8);
    media::Frame y, p;
    int frames = 0;
    while (luma.read(y)) {
        ASSERT_TRUE(planar.read(p));
        ASSERT_EQ(y.format, media::PixelFormat::GRAY8);
        ASSERT_EQ(y.width, 320);
        ASSERT_EQ(y.height, 240);
        ASSERT_EQ(y.stride, 320);
        ASSERT_EQ(y.data.size(), size_t(320 * 240));
        for (int r = 0; r < 240; ++r)
            ASSERT_EQ(std::memcmp(y.data.data() + r * 320, p.planes[0] + r * p.plane_stride[0], 320), 0)
                << "frame " << frames << " row " << r;
        ++frames;
    }
    EXPECT_FALSE(planar.read(p));
    EXPECT_EQ(frames, 75);
    EXPECT_TRUE(luma.as_stored());

    media::VideoReader deep(hi10_clip(), media::PixelFormat::GRAY8);
    ASSERT_TRUE(deep.read(y));
    EXPECT_EQ(y.width, deep.info().width);
    EXPECT_EQ(y.height, deep.info().height);
    EXPECT_FALSE(deep.as_stored());

    media::WriterOptions o;  // a reading format only
    o.width = 64;
    o.height = 48;
    o.format = media::PixelFormat::GRAY8;
    EXPECT_THROW({ media::VideoWriter w(path("gray.mp4"), o); }, media::Error);
    EXPECT_FALSE(fs::exists(path("gray.mp4")));
}

}  // namespace
