// aerohost — headless two-pass host for aerostab frame-filter plugins.
//
//   aerohost -f PLUGIN.so IN [-o OUT] [-p name=value]... [--log FILE]
//            [--pass 1|2|both] [--crf N] [--preset NAME] [--tracks FILE]
//            [--tracks-coords input|stabilized] [--draw-tracks] [--stats] [--packed]
//            [-q] [--list-params [all]] [-h]
//
// It plays the part VirtualDub plays for Deshaker: it dlopen()s the plugin
// (knowing only the C ABI in aerostab_plugin.h, never linking the core),
// decodes IN with FFmpeg for pass 1 (analysis, the plugin writes its log),
// then decodes IN again for pass 2 (render) and encodes the rendered frames
// with libx264, keeping IN's size, frame count, timestamps, display rotation
// and audio (copied untouched).
//
// Pixel formats: a planar YUV source the plugin takes (yuv420p, yuvj420p,
// yuv422p, yuv444p and their 10-bit forms, when the plugin's supports_pixfmt
// says so) goes through as it is: the decoder's planes are handed to the
// plugin, which renders into the encoder's own input frame, encoded in the
// same format (10-bit stays 10-bit). Anything else is converted to BGR24 and
// back, as is everything with --packed.
//
// Moving objects: --tracks FILE writes the plugin's confirmed tracks (ABI
// function get_objects) in MOTChallenge text form, one line per object and
// frame: frame,id,left,top,w,h,conf,-1,-1,-1 (frame 1-based; left/top 1-based
// as in MOTChallenge, i.e. the plugin's x + 1, y + 1; pixels of the input
// frame, or of the stabilized frame with --tracks-coords stabilized). --draw-tracks draws them (red boxes and ids)
// on the output. Both switch the plugin's detection on (detect=integrated)
// unless -p detect=... chose a mode.
//
// Exit status: 0 success, 1 runtime failure, 2 usage or parameter error,
//
// The parts, one file each: arguments (the command line), plugin_loader
// (dlopen and the ABI checks), input and output_checks (before the passes),
// pass1 (analysis), pass2 (render + encode), mot_writer (--tracks); this
// file only puts them in order and turns failures into messages.

#include "arguments.hpp"
#include "failure.hpp"
#include "input.hpp"
#include "interrupt.hpp"
#include "mot_writer.hpp"
#include "object_options.hpp"
#include "output_checks.hpp"
#include "param_list.hpp"
#include "pass1.hpp"
#include "pass2.hpp"
#include "plugin_loader.hpp"
#include "aerostab_common/paths.hpp"
#include "aerostab_media/media.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace aerohost {
namespace {

// The names the run writes: OUT (empty with --pass 1) and the log.
struct Names {
    std::string out, log;
};

Names names_of(const Options& o) {
    namespace paths = aerostab_common;
    Names n;
    if (o.pass != 1) n.out = o.output.empty() ? paths::strip_extension(paths::base_name(o.input)) + ".stab.mp4" : o.output;
    n.log = o.log;
    if (n.log.empty()) n.log = o.pass == 0 ? n.out + ".log" : o.input + ".aerostab.log";
    return n;
}

// Everything that can be known to fail before pass 1 starts.
void check_before_passes(const Options& o, const Names& n) {
    check_input(o.input);
    if (!o.tracks.empty()) check_tracks_writable(o.tracks);  // fail now, not after the passes
    if (o.pass != 1) {
        check_output(o.input, n.out);
        try {
            media::check_audio_copy(o.input, n.out);
        } catch (const media::Error& e) {
            runtime_error(e.what());
        }
    }
    if (o.pass == 2) {
        struct stat sb;
        if (stat(n.log.c_str(), &sb) != 0)
            runtime_error("log '" + n.log + "' does not exist (run --pass 1 first, or give --log)");
    }
}

// The passes asked for; returns the frame count (of the last pass).
int64_t run_passes(const Options& o, const Plugin& plugin, const Instance& inst, const Names& n) {
    // Planar formats go through as they are (no conversion) when the plugin takes them.
    const std::vector<media::PixelFormat> planar = o.packed ? std::vector<media::PixelFormat>() : plugin.planar_formats();
    int64_t frames = -1;
    if (o.pass != 2) {
        auto reader = open_input(o.input, planar);
        frames = run_pass1(o, inst, *reader).frames;
    }
    if (o.pass != 1) {
        // libav*'s own decoder messages were shown by pass 1 already.
        if (o.pass == 0) media::set_log_level(media::LogLevel::Quiet);
        auto reader = open_input(o.input, planar);  // a fresh decoder: the same frames from the start
        PendingOutput video(n.out);
        frames = run_pass2(o, inst, *reader, video.temp(), n.out, frames, n.log).frames;
        video.commit();
    }
    return frames;
}

int run(int argc, char** argv) {
    const Options o = parse_args(argc, argv);
    if (o.help) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (o.plugin.empty()) usage_error("no plugin given (-f PLUGIN.so); see aerohost -h");
    if (!o.list_params && o.input.empty()) usage_error("no input video given; see aerohost -h");

    media::set_log_level(o.quiet ? media::LogLevel::Quiet : media::LogLevel::Error);

    Plugin plugin(o.plugin);
    if (o.list_params) {
        list_params(plugin, o.list_all);
        return 0;
    }
    const Names n = names_of(o);
    Instance inst(plugin);
    inst.set_param("log", n.log, false);
    for (const auto& p : o.params) inst.set_param(p.first, p.second, true);
    if (!o.tracks.empty() || o.draw_tracks) configure_objects(o, plugin, inst);

    check_before_passes(o, n);
    const int64_t frames = run_passes(o, plugin, inst, n);
    if (!o.tracks.empty()) write_tracks(o, inst, frames);
    return 0;
}

}  // namespace
}  // namespace aerohost

int main(int argc, char** argv) {
    using aerohost::Failure;
    aerohost::install_signal_handlers();
    try {
        return aerohost::run(argc, argv);
    } catch (const Failure& f) {
        std::fprintf(stderr, "aerohost: %s\n", f.message.c_str());
        if (f.code == 2 && f.message.find("aerohost -h") == std::string::npos &&
            f.message.rfind("-p ", 0) != 0)
            std::fprintf(stderr, "Try 'aerohost -h' for help.\n");
        return f.code;
    } catch (const media::Error& e) {
        std::fprintf(stderr, "aerohost: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "aerohost: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aerohost: %s\n", e.what());
        return 1;
    } catch (...) {
        std::fprintf(stderr, "aerohost: unexpected error\n");
        return 1;
    }
}
