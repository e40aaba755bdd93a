// clip_run.hpp — one clip through `aeroeval compare`: the original measured
// once (its features reused for every output), then each system run and
// its output measured.
#pragma once

#include "compare/clips.hpp"
#include "compare/system_runner.hpp"
#include "metrics_engine.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aeroeval::cli {

// A runner with what it said, once, about running here.
struct System {
    std::unique_ptr<SystemRunner> runner;
    std::string unavailable;  // "" = it can run
};

struct CompareRun {
    std::string out_dir;
    MetricsOptions metrics;
    bool quiet = false;
    bool tracks_zero_based = false;  // --tracks-origin 0: the systems' boxes start at 0
    bool detection = true;           // score the systems' tracks (off: --measures shake)
    std::vector<System> systems;
    // World stills by path, registered once for all clips that use them.
    std::map<std::string, std::optional<StillRegistrar>> stills;
};

struct ClipOutcome {
    VideoMetrics original;  // features dropped
    std::vector<SystemResult> results;  // one per system, in --systems order
};

// Clip `index` of `count` (for the progress line).
ClipOutcome runClip(const Clip& clip, size_t index, size_t count, CompareRun& run);

}  // namespace aeroeval::cli
