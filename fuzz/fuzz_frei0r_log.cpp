// fuzz_frei0r_log — the frei0r filter's pass 2 (plugin/src/frei0r_adapter.cpp)
// reading a log from disk: parse_log, the "# frei0r-sig" fingerprints and
// "# frei0r-timing" lines, the frame-time lookup and begin_render's plan, all
// through the frei0r entry points as a host calls them (no host needed).
// Input: the log file's bytes. Frames are 16x16 RGBA.
// Contract: f0r_update never crashes and never draws garbage: whenever
// parse_log refuses the log, every frame comes out unchanged.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

extern "C" {
#include <frei0r.h>
}

#include "aerostab/analysis_log.hpp"
#include "fuzz_util.hpp"

namespace {

constexpr int kW = 16, kH = 16;
std::string g_path;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // One file per fuzzing process (scripts/fuzz.sh runs several at once).
    const char* dir = std::getenv("TMPDIR");
    g_path = std::string(dir && *dir ? dir : "/tmp") + "/fuzz_frei0r_log." + std::to_string(::getpid()) + ".log";
    if (!f0r_init()) fuzz::finding("f0r_init failed");
    std::atexit([] { std::remove(g_path.c_str()); });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    {
        FILE* f = std::fopen(g_path.c_str(), "wb");
        if (!f) fuzz::finding("cannot write " + g_path);
        if (size) std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    bool valid = true;
    std::vector<double> times{0.0, 33.0};
    try {
        const aerostab::AnalysisLog log = aerostab::parse_log(text);
        if (!log.frames.empty()) {
            times.push_back(log.frames.front().time);
            times.push_back(log.frames.back().time);
            times.push_back(log.frames[log.frames.size() / 2].time);
        }
    } catch (const aerostab::LogError&) {
        valid = false;
    }

    f0r_instance_t inst = f0r_construct(kW, kH);
    if (!inst) fuzz::finding("f0r_construct failed");
    double analyze = 0.0;  // pass 2
    f0r_set_param_value(inst, &analyze, 0);
    const char* path = g_path.c_str();
    f0r_set_param_value(inst, &path, 1);
    std::vector<uint32_t> in(kW * kH), out(kW * kH);
    for (size_t i = 0; i < in.size(); ++i) in[i] = 0xff000000u | static_cast<uint32_t>(i * 2654435761u >> 8);
    for (double t : times) {
        std::fill(out.begin(), out.end(), 0u);
        f0r_update(inst, t, in.data(), out.data());
        if (!valid && out != in) fuzz::finding("f0r_update changed a frame although the log does not parse");
    }
    f0r_destruct(inst);
    return 0;
}
