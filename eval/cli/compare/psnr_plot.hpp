// psnr_plot.hpp — Fig. 12 of `aeroeval compare`: the per-frame PSNR of the
// original and of each system, as DIR/CLIP.psnr.dat and (with gnuplot)
// DIR/CLIP.psnr.png.
#pragma once

#include "compare/report.hpp"

#include <string>
#include <vector>

namespace aeroeval::cli {

// The PNGs written; what could not be plotted goes to `notes`.
std::vector<std::string> writePsnrPlots(const ReportInput& in, Notes& notes);

}  // namespace aeroeval::cli
