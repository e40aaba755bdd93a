// object_options.hpp — --tracks and --draw-tracks ask the plugin for moving
// objects: they switch its detection on (detect=integrated) unless
// -p detect=... chose a mode, and its drawing (draw_tracks=1) with
// --draw-tracks. Combinations that cannot give tracks are usage errors.
#pragma once

#include "arguments.hpp"
#include "plugin_loader.hpp"

namespace aerohost {

// Call only with --tracks or --draw-tracks given; after the user's -p parameters are set.
void configure_objects(const Options& o, const Plugin& plugin, const Instance& inst);

}  // namespace aerohost
