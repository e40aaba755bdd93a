// params.hpp — the frei0r filter's parameters, in the order the short ffmpeg
// form `frei0r=aerostab:P0|P1|...` relies on. Doubles are 0..1 (GStreamer
// clamps them to that range); to_abi() maps them to the plugin's values.
#pragma once

#include <string>
#include <utility>
#include <vector>

extern "C" {
#include <frei0r.h>
}

namespace aerostab::frei0r {

enum ParamIndex { kAnalyze, kFilename, kSmoothing, kBorder, kZoom, kMaxZoom, kSmoother, kDrawTracks, kFill, kParamCount };

extern const f0r_param_info_t kParamInfo[kParamCount];

struct Settings {
    double analyze = 1.0;  // frei0r bool: >= 0.5 is on
    std::string filename;
    double smoothing = 0.15, border = 0.0, zoom = 0.0, max_zoom = 0.1, smoother = 0.0;
    double draw_tracks = 0.0;  // frei0r bool
    double fill = 0.0;         // frei0r bool: border=fill (from earlier frames), over `border`
    bool analyzing() const { return analyze >= 0.5; }
};

// f0r_set_param_value / f0r_get_param_value on one instance's settings.
// `filename_buf` holds the string handed out for kFilename.
void set_setting(Settings& s, f0r_param_t param, int index);
void get_setting(const Settings& s, f0r_param_t param, int index, std::string& filename_buf);

// The ABI parameters of pass 2 (name, text value), from the frei0r doubles.
using AbiParams = std::vector<std::pair<std::string, std::string>>;
AbiParams to_abi(const Settings& s);

// Shortest text that reads back as v, locale-independent (unlike printf).
std::string num_text(double v);

}  // namespace aerostab::frei0r
