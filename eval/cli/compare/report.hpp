// report.hpp — what `aeroeval compare` writes once every clip is done:
// Table 1 (ITF), Tables 2/3 (detection), the modern measures and speed
// (Markdown in DIR/tables.md, CSV beside it), Fig. 12 (psnr_plot.hpp) and
// the list of what was missing and why.
#pragma once

#include "compare/clip_run.hpp"
#include "compare/clips.hpp"

#include <string>
#include <utility>
#include <vector>

namespace aeroeval::cli {

// v with `digits` decimals, "n/a" when not finite.
std::string fixedOrNa(double v, int digits = 2);

// (who, why) pairs, each listed once, in the order first met.
class Notes {
public:
    void add(const std::string& who, const std::string& why);
    const std::vector<std::pair<std::string, std::string>>& list() const { return notes_; }

private:
    std::vector<std::pair<std::string, std::string>> notes_;
};

struct ReportInput {
    std::string out_dir;
    const std::vector<Clip>& clips;
    const std::vector<ClipOutcome>& outcomes;  // per clip
    std::vector<std::string> systems;          // --systems, in order
    double iou = 0.2;
    bool have_gnuplot = false;
    bool path_only = false;  // --measures shake: only the camera-path tables
};

// Writes the tables and plots; returns the Markdown (also DIR/tables.md).
std::string writeReport(const ReportInput& in);

}  // namespace aeroeval::cli
