// stage_stats.hpp — --stats: time per stage, summed over a pass
// (steady_clock), printed at the end of the pass as
//   [stats] pass=P stage=NAME frames=N ms_per_frame=X.XXX
// first the host's stages, then the plugin's own (its read-only parameter
// stage_times), if it has them.
#pragma once

#include "plugin_loader.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace aerohost {

struct StageTimes {
    using Clock = std::chrono::steady_clock;
    double decode = 0, convert = 0, plugin = 0, encode = 0;  // seconds
    static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
};

// The plugin's read-only parameter stage_times ("frames=N name=total_ms
// ..."); "" when it has none (an older plugin: host stages only).
std::string plugin_stage_times(const Instance& inst);

// The host's stages (encode in pass 2 only), then the plugin's (`plugin_text`, from plugin_stage_times).
void print_stats(int pass, int64_t frames, const StageTimes& t, const std::string& plugin_text);

}  // namespace aerohost
