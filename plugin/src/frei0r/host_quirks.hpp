// host_quirks.hpp — what particular frei0r hosts do differently from the
// frei0r spec, and how the filter copes (docs/frei0r.md, "Known host limitations").
#pragma once

extern "C" {
#include <frei0r.h>
}

namespace aerostab::frei0r {

// A string parameter's value. GStreamer's frei0r element passes a live
// string property as char* instead of the char** frei0r specifies (it passes
// char** at construction); both are recognised.
const char* string_param(f0r_param_t param);

// ffmpeg 5.1's vf_frei0r pads rows to 64 bytes without telling the plugin
// (frei0r has no stride): true when this process is ffmpeg and frames of this
// width reach filters sheared.
bool ffmpeg_pads_rows(int width);

}  // namespace aerostab::frei0r
