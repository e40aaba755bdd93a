// fuzz_frei0r_log — the frei0r filter's pass 2 (plugin/src/frei0r/) reading a
// log from disk, all through the frei0r entry points as a host calls them (no
// host needed): the plugin's parse_log with the `times` and fingerprint
// records, find_frame's time lookup, the stale-log check and begin_render's
// plan. Input: the log file's bytes. Frames are 16x16 RGBA.
// Contract: f0r_update never crashes and never draws garbage: whenever
// parse_log refuses the log, and whenever the log has RGB fingerprints of
// which none matches the frame (a log of another clip), every frame comes out
// unchanged.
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

#include <opencv2/core.hpp>

#include "aerostab/analysis_log.hpp"
#include "frame_fingerprint.hpp"
#include "fuzz_util.hpp"

namespace {

constexpr int kW = 16, kH = 16;
std::string g_path;

// Whether the log holds RGB fingerprints and none of them looks like `frame`.
bool no_fingerprint_matches(const aerostab::AnalysisLog& log, std::vector<uint32_t>& frame) {
    namespace p = aerostab::plugin;
    const aerostab::FingerprintGrid rgb{p::kFingerprintCols, p::kFingerprintRows, p::fingerprint_source(false)};
    if (!(log.fingerprints == rgb)) return false;
    const auto fp = p::fingerprint_packed(cv::Mat(kH, kW, CV_8UC4, frame.data()), true);
    for (const auto& f : log.frames)
        if (p::fingerprint_distance(fp, f.fingerprint) <= p::kFingerprintTolerance) return false;
    return true;
}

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
    std::vector<uint32_t> in(kW * kH), out(kW * kH);
    for (size_t i = 0; i < in.size(); ++i) in[i] = 0xff000000u | static_cast<uint32_t>(i * 2654435761u >> 8);
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    bool must_pass_through = false;
    std::vector<double> times{0.0, 33.0};
    try {
        const aerostab::AnalysisLog log = aerostab::parse_log(text);
        if (!log.frames.empty()) {
            times.push_back(log.frames.front().time);
            times.push_back(log.frames.back().time);
            times.push_back(log.frames[log.frames.size() / 2].time);
        }
        must_pass_through = no_fingerprint_matches(log, in);
    } catch (const aerostab::LogError&) {
        must_pass_through = true;
    }

    f0r_instance_t inst = f0r_construct(kW, kH);
    if (!inst) fuzz::finding("f0r_construct failed");
    double analyze = 0.0;  // pass 2
    f0r_set_param_value(inst, &analyze, 0);
    const char* path = g_path.c_str();
    f0r_set_param_value(inst, &path, 1);
    for (double t : times) {
        std::fill(out.begin(), out.end(), 0u);
        f0r_update(inst, t, in.data(), out.data());
        if (must_pass_through && out != in)
            fuzz::finding("f0r_update changed a frame although the log does not parse or is of another clip");
    }
    f0r_destruct(inst);
    return 0;
}
