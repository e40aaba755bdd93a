#include "object_options.hpp"

#include "failure.hpp"

#include <cstdio>
#include <string>

namespace aerohost {

void configure_objects(const Options& o, const Plugin& plugin, const Instance& inst) {
    if (!o.tracks.empty() && !plugin.has_get_objects())
        usage_error("--tracks: plugin '" + plugin.path() + "' does not report moving objects (no get_objects)");
    if (!plugin.has_param("detect"))
        usage_error("plugin '" + plugin.path() + "' has no moving-object detection (no parameter 'detect')");
    bool user_set = false;
    for (const auto& p : o.params) user_set = user_set || p.first == "detect";
    if (!user_set) inst.set_param("detect", "integrated", false);
    char buf[64] = "";
    inst.check(inst.api().get_param(inst.get(), "detect", buf, sizeof buf), "get_param(detect)");
    const std::string detect_mode = buf;
    if (detect_mode == "none") usage_error("--tracks/--draw-tracks with -p detect=none: nothing is detected");
    if (detect_mode == "after" && o.pass == 1) usage_error("with -p detect=after the tracks come from pass 2; --pass 1 has none");
    if (o.draw_tracks) {
        if (!plugin.has_param("draw_tracks"))
            usage_error("--draw-tracks: plugin '" + plugin.path() + "' cannot draw tracks (no parameter 'draw_tracks')");
        inst.set_param("draw_tracks", "1", false);
    }
    if (o.draw_tracks && o.pass == 1 && !o.quiet)
        std::fprintf(stderr, "aerohost: warning: --draw-tracks has no effect with --pass 1 (no video is written)\n");
}

}  // namespace aerohost
