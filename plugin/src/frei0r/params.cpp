#include "params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "host_quirks.hpp"
#include "messages.hpp"

namespace aerostab::frei0r {

const f0r_param_info_t kParamInfo[kParamCount] = {
    {"analyze", F0R_PARAM_BOOL,
     "on: pass 1, analyse the clip and write the log when the clip ends (frames pass through unchanged); "
     "off: pass 2, render from the log"},
    {"filename", F0R_PARAM_STRING, "analysis log path (written by pass 1, read by pass 2)"},
    {"smoothing", F0R_PARAM_DOUBLE, "smoothing radius: value x 100 frames (default 0.15 = 15 frames)"},
    {"border", F0R_PARAM_DOUBLE, "border mode: 0 crop (zoom in so no border shows), 0.5 black, 1 replicate edge"},
    {"zoom", F0R_PARAM_DOUBLE, "zoom: 0 automatic (with border crop), else a fixed zoom of 1 + value"},
    {"max_zoom", F0R_PARAM_DOUBLE, "largest automatic zoom: 1 + value (default 0.1 = 1.1)"},
    {"smoother", F0R_PARAM_DOUBLE, "camera path: 0 l1 (the smoothest path inside the crop), 0.33 gaussian, 0.67 median, 1 median+gaussian"},
    {"draw_tracks", F0R_PARAM_BOOL, "pass 2: draw the tracked moving objects (red boxes and ids) on the output"},
    {"fill", F0R_PARAM_BOOL,
     "pass 2: fill uncovered borders from the earlier frames (border=fill; a frei0r filter cannot wait for later "
     "ones); overrides border; with zoom 0 the zoom is 1"},
};

namespace {

double clamp01(double v) { return std::isfinite(v) ? std::min(1.0, std::max(0.0, v)) : 0.0; }

const char* choice3(double v, const char* a, const char* b, const char* c) {
    const long i = std::lround(clamp01(v) * 2.0);
    return i == 0 ? a : i == 1 ? b : c;
}

const char* choice4(double v, const char* a, const char* b, const char* c, const char* d) {
    const long i = std::lround(clamp01(v) * 3.0);
    return i == 0 ? a : i == 1 ? b : i == 2 ? c : d;
}

// The double settings by index (NULL for analyze's bool-as-double is fine too).
double* double_setting(Settings& s, int index) {
    switch (index) {
        case kAnalyze: return &s.analyze;
        case kSmoothing: return &s.smoothing;
        case kBorder: return &s.border;
        case kZoom: return &s.zoom;
        case kMaxZoom: return &s.max_zoom;
        case kSmoother: return &s.smoother;
        case kDrawTracks: return &s.draw_tracks;
        case kFill: return &s.fill;
        default: return nullptr;
    }
}

}  // namespace

std::string num_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

AbiParams to_abi(const Settings& s) {
    const double zoom = clamp01(s.zoom);
    return {
        {"smoothing", std::to_string(std::lround(clamp01(s.smoothing) * 100.0))},
        {"border", s.fill >= 0.5 ? "fill" : choice3(s.border, "crop", "black", "replicate")},
        {"zoom", zoom > 0.0 ? num_text(1.0 + zoom) : std::string("0")},
        {"max_zoom", num_text(1.0 + clamp01(s.max_zoom))},
        {"smoother", choice4(s.smoother, "l1", "gaussian", "median", "median+gaussian")},
        {"draw_tracks", s.draw_tracks >= 0.5 ? "1" : "0"},
    };
}

void set_setting(Settings& s, f0r_param_t param, int index) {
    if (index == kFilename) {
        try {
            s.filename = string_param(param);
        } catch (...) {
        }
        return;
    }
    double* target = double_setting(s, index);
    if (!target) return;
    const double d = *static_cast<const double*>(param);
    *target = d;
    if (index >= kSmoothing && !(d >= 0.0 && d <= 1.0))
        report(std::string("range:") + kParamInfo[index].name,
               std::string("parameter ") + kParamInfo[index].name + "=" + num_text(d) +
                   " is outside 0..1 and is clamped (see the parameter's help for the mapping)");
}

void get_setting(const Settings& s, f0r_param_t param, int index, std::string& filename_buf) {
    if (index == kFilename) {
        filename_buf = s.filename;
        *static_cast<char**>(param) = const_cast<char*>(filename_buf.c_str());  // frei0r's type; hosts only read it
        return;
    }
    const double* v = double_setting(const_cast<Settings&>(s), index);
    if (!v) return;
    const bool is_bool = index == kAnalyze || index == kDrawTracks || index == kFill;
    *static_cast<double*>(param) = is_bool ? (*v >= 0.5 ? 1.0 : 0.0) : *v;
}

}  // namespace aerostab::frei0r
