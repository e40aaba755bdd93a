// pass1.hpp — pass 1, the analysis: every frame, in order, to the plugin's
// analyze_frame; end_analysis writes the log. Prints the plugin's
// analysis_summary and the decode warnings (unless -q), and --stats.
#pragma once

#include "arguments.hpp"
#include "decode_report.hpp"
#include "plugin_loader.hpp"
#include "aerostab_media/media.hpp"

namespace aerohost {

Decoded run_pass1(const Options& o, const Instance& inst, media::VideoReader& reader);

}  // namespace aerohost
