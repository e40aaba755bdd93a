// mot_writer.hpp — --tracks: the plugin's confirmed tracks (ABI get_objects)
// of every frame in MOTChallenge text, one line per object and frame:
//   frame,id,left,top,w,h,conf,-1,-1,-1
// frame 1-based; left/top 1-based as in MOTChallenge (the plugin's x + 1,
// y + 1); pixels of the input frame, or of the stabilized frame with
// --tracks-coords stabilized. Written to a temporary file beside the target
// and renamed (aerostab_common::PendingFile), so a failure never leaves a
// partial file.
#pragma once

#include "arguments.hpp"
#include "plugin_loader.hpp"

#include <cstdint>

namespace aerohost {

// Frames 0 .. frames-1 into o.tracks; throws Failure (runtime) when it cannot.
void write_tracks(const Options& o, const Instance& inst, int64_t frames);

}  // namespace aerohost
