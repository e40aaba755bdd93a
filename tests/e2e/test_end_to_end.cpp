// End to end: aeroeval synth makes a shaky aerial clip with a known camera
// path, aerohost stabilizes it with the real plugin, and the result is decoded
// back and measured with aeroeval shake (registration to the world still).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "aerostab_media/media.hpp"

namespace fs = std::filesystem;

namespace {

struct Cmd {
    int code;
    std::string out;  // stdout and stderr together
};

Cmd run(const std::string& cmd) {
    Cmd r{-1, ""};
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string dir() {
    static const std::string d = [] {
        const std::string p = std::string(E2E_DIR);
        fs::create_directories(p);
        return p;
    }();
    return d;
}

const std::string kStill = AEROSTAB_SAMPLES_DIR "/aero1.jpg";

// The clip: 400x300, 120 frames at 30 fps, 2.5 px RMS shake, slow pan. ctest runs
// each test in its own process after e2e.setup (Setup.ShakyClip) has made it;
// a process run on its own makes it when it is missing.
std::string make_shaky_clip(const std::string& p) {
    const std::string tmp = p + ".part.mp4";
    const Cmd r = run(std::string(AEROEVAL_BIN) + " synth --image " + kStill + " -o " + tmp +
                      " --size 400x300 --frames 120 --fps 30 --seed 11 --quiet");
    EXPECT_EQ(r.code, 0) << r.out;
    if (r.code == 0) fs::rename(tmp, p);
    return p;
}

const std::string& shaky_clip() {
    static const std::string clip = [] {
        const std::string p = dir() + "/shaky.mp4";
        return fs::exists(p) ? p : make_shaky_clip(p);
    }();
    return clip;
}

double json_number(const std::string& json, const std::string& key) {
    const std::regex re("\"" + key + "\": *([-0-9.eE]+)");
    std::smatch m;
    if (!std::regex_search(json, m, re)) return -1.0;
    return std::stod(m[1]);
}

struct Shake {
    double px = -1, scale = -1;
};

Shake measure_uncached(const std::string& video) {
    const Cmd r = run(std::string(AEROEVAL_BIN) + " shake " + video + " --image " + kStill + " --json - --quiet");
    EXPECT_EQ(r.code, 0) << r.out;
    return {json_number(r.out, "shake_px"), json_number(r.out, "mean_scale")};
}

// The input's figure, needed by several tests: e2e.setup measures it once
// into shaky.shake (registering 120 frames to the still costs more than
// stabilizing them); a process run on its own measures it when it is missing.
std::string input_figure_file() { return dir() + "/shaky.shake"; }

Shake measure(const std::string& video) {
    if (video != shaky_clip()) return measure_uncached(video);
    static const Shake input = [&] {
        Shake s;
        std::ifstream f(input_figure_file());
        if (f >> s.px >> s.scale) return s;
        return measure_uncached(video);
    }();
    return input;
}

std::string aerohost() { return std::string(AEROHOST_BIN) + " -f " + AEROSTAB_PLUGIN + " -q "; }

}  // namespace

TEST(Setup, ShakyClip) {
    const std::string p = dir() + "/shaky.mp4";
    fs::remove(p);
    fs::remove(input_figure_file());
    make_shaky_clip(p);
    ASSERT_TRUE(fs::exists(p));
    const Shake s = measure_uncached(p);
    ASSERT_GT(s.px, 0.0);
    ASSERT_GT(s.scale, 0.0);
    const std::string tmp = input_figure_file() + ".part";
    { std::ofstream(tmp) << s.px << " " << s.scale << "\n"; }
    fs::rename(tmp, input_figure_file());
}

TEST(EndToEnd, StabilizedClipKeepsEveryFrameAndIsSteadier) {
    const std::string out = dir() + "/stab.mp4";
    fs::remove(out);
    const Cmd r = run(aerohost() + shaky_clip() + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;

    media::VideoReader in(shaky_clip(), media::PixelFormat::BGR24), res(out, media::PixelFormat::BGR24);
    EXPECT_EQ(res.info().width, in.info().width);
    EXPECT_EQ(res.info().height, in.info().height);
    EXPECT_EQ(res.info().frame_rate.num * in.info().frame_rate.den, in.info().frame_rate.num * res.info().frame_rate.den);
    media::Frame a, b;
    int64_t n_in = 0, n_out = 0;
    while (in.read(a)) ++n_in;
    while (res.read(b)) ++n_out;
    EXPECT_EQ(n_in, 120);
    EXPECT_EQ(n_out, n_in);

    const Shake before = measure(shaky_clip()), after = measure(out);
    std::printf("residual shake: input %.3f px, aerostab %.3f px; view scale %.4f -> %.4f (zoom %+.2f%%)\n",
                before.px, after.px, before.scale, after.scale, 100.0 * (after.scale / before.scale - 1.0));
    EXPECT_GT(before.px, 2.0);                 // the clip really shakes
    EXPECT_LT(after.px, 0.35 * before.px);     // and the output clearly does not
    EXPECT_LT(after.scale / before.scale, 1.05);  // for at most a 5% zoom
}

TEST(EndToEnd, SecondPassReplaysTheLogWithOtherSmoothing) {
    const std::string log = dir() + "/replay.log", out = dir() + "/replay.mp4";
    ASSERT_EQ(run(aerohost() + shaky_clip() + " --pass 1 --log " + log).code, 0);
    ASSERT_TRUE(fs::exists(log));
    const Cmd r = run(aerohost() + shaky_clip() + " --pass 2 --log " + log + " -o " + out +
                      " -p smoothing=5 -p border=black");
    ASSERT_EQ(r.code, 0) << r.out;
    // Gentler smoothing leaves more shake than the default, but still less than the input.
    const Shake s = measure(out), in = measure(shaky_clip());
    EXPECT_LT(s.px, in.px);
}

TEST(EndToEnd, BadLogAndBadParametersFailWithoutOutput) {
    const std::string out = dir() + "/bad.mp4";
    fs::remove(out);
    const std::string damaged = dir() + "/damaged.log";
    {
        std::ofstream f(damaged);
        f << "aerostab-log 1\nwidth 400\nheight 300\nfps 30/1\nframes 2\nframe 0 0 1 0 0 0 0 0 1 first\nframe 1 oops\n";
    }
    Cmd r = run(aerohost() + shaky_clip() + " --pass 2 --log " + damaged + " -o " + out);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.out.find("line 7"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));

    // A log from another clip: 120 frames expected, this one has 2 (well-formed).
    const std::string other = dir() + "/other.log";
    {
        std::ofstream f(other);
        f << "aerostab-log 1\nwidth 400\nheight 300\nfps 30/1\nframes 2\nframe 0 0 1 0 0 0 0 0 1 first\n"
             "frame 1 0.033 1 0 0 0 10 10 1 -\n";
    }
    r = run(aerohost() + shaky_clip() + " --pass 2 --log " + other + " -o " + out);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.out.find("2 frames"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));

    r = run(aerohost() + shaky_clip() + " -o " + out + " -p smoothing=-3");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("out of range"), std::string::npos) << r.out;
    r = run(aerohost() + shaky_clip() + " -o " + out + " -p no_such_param=1");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("no_such_param"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
}

// Two shots joined by a hard cut (aerial still, then the Songdo still): the
// log flags the one cut, every frame comes out, and the second shot is
// stabilized on its own (no swing carried over from the first).
TEST(EndToEnd, SceneCutRestartsThePath) {
    const std::string a = dir() + "/shot-a.mp4", b = dir() + "/shot-b.mp4", joined = dir() + "/cut.mp4";
    // The Songdo still at 800 px: registering each frame to it (aeroeval
    // shake) costs a third less than to the 1920 px sample, same content.
    const std::string songdo = dir() + "/songdo800.jpg";
    ASSERT_EQ(run("ffmpeg -v error -y -i " AEROSTAB_SAMPLES_DIR "/songdo_00003_1080p.jpg -vf scale=800:-2 " + songdo).code, 0);
    const std::string synth = std::string(AEROEVAL_BIN) + " synth --size 400x300 --frames 60 --fps 30 --quiet ";
    ASSERT_EQ(run(synth + "--image " + kStill + " -o " + a + " --seed 13").code, 0);
    ASSERT_EQ(run(synth + "--image " + songdo + " -o " + b + " --seed 14").code, 0);
    const Cmd c = run("ffmpeg -v error -y -i " + a + " -i " + b +
                      " -filter_complex '[0:v][1:v]concat=n=2:v=1[v]' -map '[v]' -c:v libx264 -preset veryfast -crf 16 " +
                      joined);
    ASSERT_EQ(c.code, 0) << c.out;
    const std::string log = dir() + "/cut.log", out = dir() + "/cut.stab.mp4";
    const Cmd r = run(std::string(AEROHOST_BIN) + " -f " + AEROSTAB_PLUGIN + " " + joined + " --log " + log + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("aerohost: pass 1: 120 frames; 1 scene cut (the path restarts)"), std::string::npos) << r.out;
    std::ifstream in(log);
    std::vector<int64_t> cuts;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("frame ", 0) != 0 || line.find("cut") == std::string::npos) continue;
        cuts.push_back(std::stoll(line.substr(6)));
    }
    EXPECT_EQ(cuts, std::vector<int64_t>{60});
    media::VideoReader res(out, media::PixelFormat::BGR24);
    media::Frame f;
    int64_t n = 0;
    while (res.read(f)) ++n;
    EXPECT_EQ(n, 120);
    // The second shot, measured against its own still.
    const std::string tail = dir() + "/cut.tail.mp4", tail_in = dir() + "/cut.tail.in.mp4";
    for (const auto& [src, dst] : {std::pair{out, tail}, std::pair{joined, tail_in}})
        ASSERT_EQ(run("ffmpeg -v error -y -i " + src + " -vf trim=start_frame=60,setpts=PTS-STARTPTS -c:v libx264 "
                      "-preset veryfast -crf 12 " + dst).code, 0);
    auto shake_of = [&](const std::string& v) {
        const Cmd s = run(std::string(AEROEVAL_BIN) + " shake " + v + " --image " + songdo + " --json - --quiet");
        EXPECT_EQ(s.code, 0) << s.out;
        return json_number(s.out, "shake_px");
    };
    const double before = shake_of(tail_in), after = shake_of(tail);
    std::printf("[ figures  ] second shot after the cut: input %.3f px, aerostab %.3f px\n", before, after);
    EXPECT_LT(after, 0.4 * before);
}
