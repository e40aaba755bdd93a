#include "stage_stats.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace aerohost {
namespace {

void print_stage(int pass, const std::string& name, int64_t frames, double total_ms) {
    std::fprintf(stderr, "[stats] pass=%d stage=%s frames=%lld ms_per_frame=%.3f\n", pass, name.c_str(),
                 (long long)frames, frames > 0 ? total_ms / double(frames) : 0.0);
}

// The "name=total_ms" tokens of `text`; "frames=N" sets `frames`. Tokens
// that are not name=number are skipped.
std::vector<std::pair<std::string, double>> parse_stage_times(const std::string& text, int64_t& frames) {
    std::vector<std::pair<std::string, double>> stages;
    size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        size_t j = i;
        while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        const std::string tok = text.substr(i, j - i);
        i = j;
        const size_t eq = tok.find('=');
        if (eq == std::string::npos || eq == 0) continue;
        char* end = nullptr;
        const std::string value = tok.substr(eq + 1);
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end || !std::isfinite(v)) continue;  // not a number: not a stage
        if (tok.compare(0, eq, "frames") == 0) frames = static_cast<int64_t>(v);
        else stages.emplace_back(tok.substr(0, eq), v);
    }
    return stages;
}

}  // namespace

std::string plugin_stage_times(const Instance& inst) {
    std::vector<char> buf(4096);
    aerostab_status st = inst.api().get_param(inst.get(), "stage_times", buf.data(), buf.size());
    if (st == AEROSTAB_ERR_BAD_VALUE) {  // too small a buffer, most likely
        buf.resize(1 << 16);
        st = inst.api().get_param(inst.get(), "stage_times", buf.data(), buf.size());
    }
    return st == AEROSTAB_OK ? std::string(buf.data()) : std::string();
}

void print_stats(int pass, int64_t frames, const StageTimes& t, const std::string& plugin_text) {
    print_stage(pass, "decode", frames, t.decode * 1e3);
    print_stage(pass, "convert", frames, t.convert * 1e3);
    print_stage(pass, "plugin", frames, t.plugin * 1e3);
    if (pass == 2) print_stage(pass, "encode", frames, t.encode * 1e3);
    int64_t n = frames;
    for (const auto& [name, ms] : parse_stage_times(plugin_text, n)) {
        if (name == "fallbacks")  // a count, not milliseconds
            std::fprintf(stderr, "[stats] pass=%d fallbacks=%lld frames=%lld\n", pass, (long long)ms, (long long)n);
        else
            print_stage(pass, name, n, ms);
    }
}

}  // namespace aerohost
