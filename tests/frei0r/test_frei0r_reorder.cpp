// Pass 1 of the frei0r filter fed by several instances at once, as MLT does
// with real_time=-N (one instance per worker thread, each taking its frames in
// time order): the shared analysis must write the same log as one instance fed
// in order, however late one thread brings its frame. The real filter
// (<build>/frei0r-1/aerostab.so) is loaded and called as a host calls it, so
// the schedule is exact rather than left to a loaded machine. With the same
// clip and log: pass 2 with the `fill` parameter (border=fill), which a frei0r
// filter can only do from earlier frames (it cannot hold frames back).
#include <dlfcn.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include <frei0r.h>
}

namespace fs = std::filesystem;

namespace {

constexpr int kW = 160, kH = 120;  // small: the test runs under ASan too

struct Frei0r {
    void* handle = nullptr;
    int (*init)() = nullptr;
    void (*deinit)() = nullptr;
    f0r_instance_t (*construct)(unsigned, unsigned) = nullptr;
    void (*destruct)(f0r_instance_t) = nullptr;
    void (*set_param)(f0r_instance_t, f0r_param_t, int) = nullptr;
    void (*update)(f0r_instance_t, double, const uint32_t*, uint32_t*) = nullptr;

    Frei0r() {
        handle = dlopen(FREI0R_DIR "/aerostab.so", RTLD_NOW | RTLD_LOCAL);
        if (!handle) return;
        init = reinterpret_cast<int (*)()>(dlsym(handle, "f0r_init"));
        deinit = reinterpret_cast<void (*)()>(dlsym(handle, "f0r_deinit"));
        construct = reinterpret_cast<f0r_instance_t (*)(unsigned, unsigned)>(dlsym(handle, "f0r_construct"));
        destruct = reinterpret_cast<void (*)(f0r_instance_t)>(dlsym(handle, "f0r_destruct"));
        set_param = reinterpret_cast<void (*)(f0r_instance_t, f0r_param_t, int)>(dlsym(handle, "f0r_set_param_value"));
        update = reinterpret_cast<void (*)(f0r_instance_t, double, const uint32_t*, uint32_t*)>(
            dlsym(handle, "f0r_update"));
    }
    ~Frei0r() {
        if (handle) dlclose(handle);
    }
    bool ok() const { return init && deinit && construct && destruct && set_param && update; }
};

// A shaky clip of the aerial still: frame i is a crop moved by a few pixels.
std::vector<std::vector<uint32_t>> shaky_frames(int count) {
    cv::Mat still = cv::imread(SAMPLES_DIR "/aero1.jpg", cv::IMREAD_COLOR);
    std::vector<std::vector<uint32_t>> frames;
    if (still.empty()) return frames;
    cv::resize(still, still, cv::Size(kW + 40, kH + 40), 0, 0, cv::INTER_AREA);
    cv::RNG rng(7);
    for (int i = 0; i < count; ++i) {
        const int dx = 20 + static_cast<int>(std::lround(rng.gaussian(4.0))) + i / 4;
        const int dy = 20 + static_cast<int>(std::lround(rng.gaussian(4.0)));
        cv::Mat rgba;
        cv::cvtColor(still(cv::Rect(std::clamp(dx, 0, 40), std::clamp(dy, 0, 40), kW, kH)), rgba, cv::COLOR_BGR2RGBA);
        std::vector<uint32_t> f(static_cast<size_t>(kW) * kH);
        std::memcpy(f.data(), rgba.data, f.size() * 4);
        frames.push_back(std::move(f));
    }
    return frames;
}

std::string read_text(const std::string& path) {
    std::ifstream s(path);
    std::ostringstream t;
    t << s.rdbuf();
    return t.str();
}

// Pass 1 into LOG with N instances; deliveries[k] = {instance, frame index},
// in the order the host calls f0r_update. Returns the log's text.
std::string pass1(const Frei0r& f, const std::string& log, int instances,
                  const std::vector<std::pair<int, int>>& deliveries,
                  const std::vector<std::vector<uint32_t>>& frames) {
    fs::remove(log);
    EXPECT_EQ(f.init(), 1);
    std::vector<f0r_instance_t> in;
    for (int i = 0; i < instances; ++i) in.push_back(f.construct(kW, kH));
    std::vector<uint32_t> out(static_cast<size_t>(kW) * kH);
    const char* path = log.c_str();
    for (const auto& [who, index] : deliveries) {
        double analyze = 1.0;
        f.set_param(in[static_cast<size_t>(who)], &analyze, 0);                        // analyze
        f.set_param(in[static_cast<size_t>(who)], const_cast<char**>(&path), 1);       // filename
        f.update(in[static_cast<size_t>(who)], index / 30.0, frames[static_cast<size_t>(index)].data(), out.data());
        EXPECT_EQ(out, frames[static_cast<size_t>(index)]) << "pass 1 passes frames through unchanged";
    }
    for (auto* i : in) f.destruct(i);  // the last one out writes the log
    f.deinit();
    return read_text(log);
}

// The log without the adapter's own notes (they name the instance count).
std::string body(const std::string& log) {
    std::istringstream in(log);
    std::string out;
    for (std::string line; std::getline(in, line);)
        if (line.rfind("# frei0r:", 0) != 0) out += line + "\n";
    return out;
}

// "most_held N" of the notes: the most frames the reorder buffer held at once.
int most_held(const std::string& log) {
    const auto p = log.find(" most_held ");
    return p == std::string::npos ? -1 : std::atoi(log.c_str() + p + 11);
}

std::string notes(const std::string& log) {
    std::istringstream in(log);
    std::string out;
    for (std::string line; std::getline(in, line);)
        if (line.rfind("# frei0r: frames", 0) == 0) out += line;
    return out;
}

// The clip every test here uses (the fixture makes it once).
const std::vector<std::vector<uint32_t>>& frames_of_clip();

class Frei0rReorder : public ::testing::Test {
protected:
    // The clip and the reference log (one instance, frames in order), made once.
    static void SetUpTestSuite() {
        dir_ = fs::path(FREI0R_TEST_DIR) / "reorder";
        fs::create_directories(dir_);
        frames_ = shaky_frames(kFrames);
        Frei0r f;
        if (!f.ok() || frames_.size() != size_t(kFrames)) return;
        std::vector<std::pair<int, int>> in_order;
        for (int i = 0; i < kFrames; ++i) in_order.emplace_back(0, i);
        single_ = pass1(f, (dir_ / "single.log").string(), 1, in_order, frames_);
    }
    void SetUp() override {
        ASSERT_TRUE(f_.ok()) << "cannot load " FREI0R_DIR "/aerostab.so: " << dlerror();
        ASSERT_EQ(frames_.size(), size_t(kFrames)) << "cannot read " SAMPLES_DIR "/aero1.jpg";
        ASSERT_NE(single_.find("\nframes " + std::to_string(kFrames) + "\n"), std::string::npos) << single_;
    }

public:
    static const std::vector<std::vector<uint32_t>>& clip() { return frames_; }

protected:
    static constexpr int kFrames = 100;
    static inline fs::path dir_;
    static inline std::vector<std::vector<uint32_t>> frames_;
    static inline std::string single_;
    Frei0r f_;
};

// Three workers take frames round-robin; worker 0 stalls on frame 9 while the
// other two run on to frame 40 (31 frames ahead), then everyone goes on.
const std::vector<std::vector<uint32_t>>& frames_of_clip() { return Frei0rReorder::clip(); }

TEST_F(Frei0rReorder, SlowThreadGivesTheSameLog) {
    std::vector<std::pair<int, int>> order;
    for (int i = 0; i < 9; ++i) order.emplace_back(i % 3, i);
    int next = 10, w = 1;
    for (; next <= 40; ++next, w = 3 - w) order.emplace_back(w, next);  // workers 1 and 2 only
    order.emplace_back(0, 9);
    for (int i = next; i < kFrames; ++i) order.emplace_back(i % 3, i);
    const std::string multi = pass1(f_, (dir_ / "slow.log").string(), 3, order, frames_);
    std::printf("[ figures  ] %s\n", notes(multi).c_str());
    EXPECT_NE(notes(multi).find("frames 100 instances 3 repeats 0 late 0"), std::string::npos) << notes(multi);
    EXPECT_EQ(most_held(multi), 34) << "frames 7, 8 and 10..40 wait for frame 9, which then joins them";
    EXPECT_EQ(body(multi), body(single_));
}

// The third worker is slow to start: its first frame (2) comes after ten later
// frames, before any frame of it was seen.
TEST_F(Frei0rReorder, LateStartingThreadGivesTheSameLog) {
    std::vector<std::pair<int, int>> order{{0, 0}, {1, 1}};
    for (int i = 3; i <= 12; ++i) order.emplace_back(i % 2, i);
    order.emplace_back(2, 2);
    for (int i = 13; i < kFrames; ++i) order.emplace_back(i % 3, i);
    const std::string multi = pass1(f_, (dir_ / "start.log").string(), 3, order, frames_);
    std::printf("[ figures  ] %s\n", notes(multi).c_str());
    EXPECT_NE(notes(multi).find("frames 100 instances 3 repeats 0 late 0"), std::string::npos) << notes(multi);
    EXPECT_EQ(body(multi), body(single_));
}

// MLT makes one instance per frame size (preview scaling): an instance of
// another size, whose frames are ignored, is not waited for either.
TEST_F(Frei0rReorder, OtherSizeInstanceIsNotWaitedFor) {
    EXPECT_EQ(f_.init(), 1);
    const std::string log = (dir_ / "size.log").string();
    fs::remove(log);
    f0r_instance_t main = f_.construct(kW, kH), small = f_.construct(kW / 2, kH / 2);
    const char* path = log.c_str();
    double analyze = 1.0;
    for (auto* i : {main, small}) {
        f_.set_param(i, &analyze, 0);
        f_.set_param(i, const_cast<char**>(&path), 1);
    }
    std::vector<uint32_t> out(static_cast<size_t>(kW) * kH), tiny(static_cast<size_t>(kW / 2) * (kH / 2), 0u),
        tiny_out(tiny.size());
    f_.update(main, 0.0, frames_[0].data(), out.data());
    f_.update(small, 0.0, tiny.data(), tiny_out.data());
    // The main instance goes on; the analysis must not wait for the small one
    // (it would hold 64 frames, then lose none but keep them all in memory).
    for (int i = 1; i < kFrames; ++i) f_.update(main, i / 30.0, frames_[static_cast<size_t>(i)].data(), out.data());
    f_.destruct(main);
    f_.destruct(small);
    f_.deinit();
    const std::string text = read_text(log);
    std::printf("[ figures  ] %s\n", notes(text).c_str());
    EXPECT_NE(notes(text).find("frames 100 instances 2 repeats 0 late 0 wrong_size 1"), std::string::npos)
        << notes(text);
    EXPECT_LE(most_held(text), 17) << "held frames for the other size's instance";
    EXPECT_EQ(body(text), body(single_));
}

// One instance stops bringing frames but stays alive (an idle worker): the
// others' frames are held up to the buffer's cap, then analysed in order; none
// is lost and the log is the same.
TEST_F(Frei0rReorder, IdleInstanceHoldsUpNothingForever) {
    std::vector<std::pair<int, int>> order{{0, 0}};
    for (int i = 1; i < kFrames; ++i) order.emplace_back(1 + i % 2, i);
    const std::string multi = pass1(f_, (dir_ / "idle.log").string(), 3, order, frames_);
    std::printf("[ figures  ] %s\n", notes(multi).c_str());
    EXPECT_NE(notes(multi).find("frames 100 instances 3 repeats 0 late 0"), std::string::npos) << notes(multi);
    EXPECT_EQ(most_held(multi), 65) << "held up to the cap of 64 frames, never more";
    EXPECT_EQ(body(multi), body(single_));
}

// Pass 2 over the clip in order, border black (0.5) at zoom 1 or fill: the
// count of black pixels (all channels below 8) of each output frame.
std::vector<int> black_pixels(const Frei0r& f, const std::string& log, bool fill) {
    EXPECT_EQ(f.init(), 1);
    f0r_instance_t in = f.construct(kW, kH);
    double analyze = 0.0, border = 0.5, zoom = 0.0, on = fill ? 1.0 : 0.0;
    const char* path = log.c_str();
    f.set_param(in, &analyze, 0);
    f.set_param(in, const_cast<char**>(&path), 1);
    f.set_param(in, &border, 3);
    f.set_param(in, &zoom, 4);
    f.set_param(in, &on, 8);  // fill
    std::vector<int> black;
    std::vector<uint32_t> out(static_cast<size_t>(kW) * kH);
    for (int i = 0; i < int(frames_of_clip().size()); ++i) {
        f.update(in, i / 30.0, frames_of_clip()[static_cast<size_t>(i)].data(), out.data());
        black.push_back(int(std::count_if(out.begin(), out.end(), [](uint32_t p) {
            return (p & 0xf8) == 0 && ((p >> 8) & 0xf8) == 0 && ((p >> 16) & 0xf8) == 0;
        })));
    }
    f.destruct(in);
    f.deinit();
    return black;
}

TEST_F(Frei0rReorder, PassTwoFillUsesEarlierFrames) {
    const std::string log = (dir_ / "single.log").string();
    const std::vector<int> black = black_pixels(f_, log, false), filled = black_pixels(f_, log, true);
    ASSERT_EQ(black.size(), size_t(kFrames));
    ASSERT_EQ(filled.size(), size_t(kFrames));
    int black_later = 0, filled_later = 0;
    for (int i = 10; i < kFrames; ++i) black_later += black[size_t(i)], filled_later += filled[size_t(i)];
    std::printf("[ figures  ] black pixels of frames 10..99: %d with border black, %d with fill\n", black_later,
                filled_later);
    ASSERT_GT(black_later, 2000) << "the clip must leave borders at zoom 1";
    EXPECT_LT(filled_later, black_later / 20) << "the earlier frames fill the borders";
    // Frame 0 has no earlier frame: its border is the fallback (extrapolated), not black either.
    EXPECT_LE(filled[0], black[0]);
}

}  // namespace
