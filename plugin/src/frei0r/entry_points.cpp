// entry_points.cpp — aerostab as a frei0r filter (ffmpeg -vf frei0r, MLT:
// melt/Kdenlive/Shotcut, GStreamer frei0r-filter-*): the f0r_* functions the
// hosts call, a thin layer over the C ABI of aerostab_plugin.h (abi.hpp).
// docs/frei0r.md has the user side and the host facts this relies on:
//
//  * frei0r has no "end of stream" and no frame index: f0r_update gets a
//    time only. Pass 1 (analysis_session.hpp) hands each frame's time to the
//    plugin, which records it in the log; pass 2 (render.hpp) asks the plugin
//    for the log frame with the nearest time (find_frame): both passes come
//    from the same host, so the unit does not matter (frame_time.hpp).
//  * Hosts construct instances only to read defaults (MLT -query at 720x576,
//    GStreamer's registry scan at 640x480): f0r_construct and f0r_destruct of
//    an instance that saw no frame touch no file.
//  * Hosts set every parameter before every frame and render frames again
//    (MLT repeats the last frame): a repeated time in pass 1 is analysed
//    once, in pass 2 it renders the same log frame again.
#include <pthread.h>

#include <cstring>
#include <exception>
#include <mutex>
#include <string>

// frei0r.h has no extern "C" of its own; its functions are the module's exports.
#pragma GCC visibility push(default)
extern "C" {
#include <frei0r.h>
}
#pragma GCC visibility pop

#include "abi.hpp"
#include "host_quirks.hpp"
#include "instance.hpp"
#include "messages.hpp"

using namespace aerostab::frei0r;

namespace {

std::mutex g_init_mutex;
int g_init_count = 0;

}  // namespace

extern "C" {

int f0r_init(void) {
    std::lock_guard<std::mutex> lock(g_init_mutex);
    F0R_TRACE("f0r_init (count %d)", g_init_count);
    if (!api()) return 0;
    ++g_init_count;
    return 1;
}

void f0r_deinit(void) {
    {
        std::lock_guard<std::mutex> lock(g_init_mutex);
        F0R_TRACE("f0r_deinit (count %d)", g_init_count);
        if (g_init_count == 0 || --g_init_count > 0) return;
    }
    // Last deinit: a host about to unload us (MLT calls deinit before it
    // destroys its instances). Write any pass-1 log still open; the
    // instances' later f0r_destruct find their session finished.
    finish_all_sessions();
}

void f0r_get_plugin_info(f0r_plugin_info_t* info) {
    info->name = "aerostab";  // = the file's base name: MLT's service is frei0r.<file name>
    info->author = "aerostab";
    info->plugin_type = F0R_PLUGIN_TYPE_FILTER;
    info->color_model = F0R_COLOR_MODEL_RGBA8888;
    info->frei0r_version = FREI0R_MAJOR_VERSION;
    info->major_version = 0;
    info->minor_version = 1;
    info->num_params = kParamCount;
    info->explanation =
        "Two-pass video stabilizer for aerial video: pass 1 (analyze on) writes a log, pass 2 (analyze off) renders "
        "from it";
}

void f0r_get_param_info(f0r_param_info_t* info, int index) {
    if (index >= 0 && index < kParamCount) *info = kParamInfo[index];
}

f0r_instance_t f0r_construct(unsigned int width, unsigned int height) {
    // No file is touched here: hosts construct instances only to read defaults.
    if (width == 0 || height == 0 || width > 32768 || height > 32768) return nullptr;
    try {
        auto* in = new Instance;
        in->width = static_cast<int>(width);
        in->height = static_cast<int>(height);
        F0R_TRACE("f0r_construct %ux%u -> %p (thread %lx)", width, height, static_cast<void*>(in),
                  (unsigned long)pthread_self());
        return in;
    } catch (...) {
        return nullptr;
    }
}

void f0r_destruct(f0r_instance_t instance) {
    auto* in = static_cast<Instance*>(instance);
    if (!in) return;
    F0R_TRACE("f0r_destruct %p (thread %lx)", instance, (unsigned long)pthread_self());
    try {
        leave_session(in->session, in);
        const Renderer& r = in->render;
        if (r.unchanged > 0)
            report("", "pass 2 of " + in->settings.filename + ": " + std::to_string(r.rendered) + " frames stabilized, " +
                           std::to_string(r.unchanged) + " passed through unchanged (reasons above)");
    } catch (...) {
    }
    delete in;
}

void f0r_set_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (in && param) set_setting(in->settings, param, index);
}

void f0r_get_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (in && param) get_setting(in->settings, param, index, in->filename_buf);
}

void f0r_update(f0r_instance_t instance, double time, const uint32_t* inframe, uint32_t* outframe) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !outframe) return;
    F0R_TRACE("f0r_update %p time %.17g analyze %g filename '%s' (thread %lx)", instance, time, in->settings.analyze,
              in->settings.filename.c_str(), (unsigned long)pthread_self());
    if (!inframe) {  // not a filter call; never leave the output undefined
        std::memset(outframe, 0, static_cast<size_t>(in->width) * in->height * 4);
        return;
    }
    try {
        if (ffmpeg_pads_rows(in->width)) {
            pass_through(inframe, outframe, in->width, in->height);
            report("ffmpeg-width", "ffmpeg's frei0r filter pads the rows of frames whose width is not a multiple of 16 "
                                   "(here " + std::to_string(in->width) + "), so frei0r filters see sheared frames; "
                                   "nothing is analysed or rendered: crop or scale to a width that is a multiple of 16 first, "
                                   "e.g. -vf \"crop=floor(iw/16)*16:ih,frei0r=aerostab:...\"");
            return;
        }
        if (in->settings.analyzing()) {
            update_analyze(*in, time, inframe, outframe);
        } else {
            if (in->session) leave_session(in->session, in);  // analyze switched off: pass 1 ends here
            update_render(*in, time, inframe, outframe);
        }
    } catch (const std::exception& e) {
        pass_through(inframe, outframe, in->width, in->height);
        report(std::string("exc:") + e.what(), std::string("internal error: ") + e.what() + "; frame unchanged");
    } catch (...) {
        pass_through(inframe, outframe, in->width, in->height);
        report("exc", "internal error; frame unchanged");
    }
}

void f0r_update2(f0r_instance_t instance, double time, const uint32_t* inframe1, const uint32_t* /*inframe2*/,
                 const uint32_t* /*inframe3*/, uint32_t* outframe) {
    f0r_update(instance, time, inframe1, outframe);
}

}  // extern "C"
