#include "arguments.hpp"

#include "failure.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iterator>

namespace aerohost {

const char* const kUsage =
    "Usage: aerohost -f PLUGIN.so IN [-o OUT] [-p name=value]... [--log FILE]\n"
    "                [--pass 1|2|both] [--crf N] [--preset NAME] [--tracks FILE]\n"
    "                [--tracks-coords input|stabilized] [--draw-tracks] [--mask FILE] [--stats]\n"
    "                [--packed] [-q] [--list-params [all]] [-h]\n"
    "\n"
    "Stabilizes the video IN with an aerostab plugin in two passes (1: analysis, which\n"
    "writes the plugin's log; 2: render) and writes H.264 video with IN's audio copied.\n"
    "Size, frame count, timestamps (also variable frame rate), rotation and colour\n"
    "metadata are kept. A yuv420p/yuvj420p/yuv422p/yuv444p source, 8 or 10 bits, is\n"
    "rendered in its own format and encoded in it (10-bit stays 10-bit); others are\n"
    "converted to BGR and encoded 4:2:0 8-bit. Odd sizes that 4:2:0 or 4:2:2 cannot\n"
    "code are encoded 4:4:4 (H.264 High 4:4:4).\n"
    "\n"
    "  -f PLUGIN.so     the plugin to load (a name without '/' is taken from the current\n"
    "                   directory)\n"
    "  IN               input video, any format FFmpeg reads\n"
    "  -o OUT           output video; default: IN's base name + .stab.mp4 in the current\n"
    "                   directory. The container follows the extension (.mp4 .mov .mkv).\n"
    "  -p name=value    set a plugin parameter (repeatable; see --list-params)\n"
    "  --log FILE       the pass-1 log; default: OUT + .log, or IN + .aerostab.log with\n"
    "                   --pass 1 / --pass 2 (so that separate runs find each other)\n"
    "  --pass 1|2|both  1: analysis only (writes the log, no video); 2: render only, from\n"
    "                   an existing log; both (default)\n"
    "  --crf N          x264 constant rate factor 0..51, lower is better (default 18)\n"
    "  --preset NAME    x264 preset: ultrafast superfast veryfast faster fast medium\n"
    "                   slow slower veryslow placebo (default medium)\n"
    "  --tracks FILE    write the moving objects' tracks in MOTChallenge form\n"
    "                   (frame,id,left,top,w,h,conf,-1,-1,-1; frame and left/top 1-based,\n"
    "                   pixels); turns the\n"
    "                   plugin's detection on (-p detect=integrated) unless -p detect= is given;\n"
    "                   with -p detect=after the tracks come from pass 2\n"
    "  --tracks-coords input|stabilized\n"
    "                   boxes in input-frame (default) or stabilized-frame pixels\n"
    "  --draw-tracks    draw the tracks (red boxes with ids) on the output video\n"
    "  --mask FILE      write each output frame's validity mask (its own input, filled\n"
    "                   from other frames with -p border=fill, or empty) to FILE, the\n"
    "                   run-length format aeroeval reads (docs/border_fill.md)\n"
    "  --stats          at the end of each pass print one line per stage to stderr:\n"
    "                   [stats] pass=P stage=NAME frames=N ms_per_frame=X.XXX\n"
    "                   host stages decode (demux+decode), convert (pixel format\n"
    "                   conversion, 0 when none), plugin (inside analyze_frame/\n"
    "                   render_frame), encode (pass 2: encoder and muxer), then the\n"
    "                   plugin's own stages (its read-only parameter stage_times), if any;\n"
    "                   its count fallbacks=F as [stats] pass=1 fallbacks=F frames=N\n"
    "  --packed         convert every frame to BGR24 and back, even a planar YUV\n"
    "                   source (the path of older plugins; for comparison)\n"
    "  -q               quiet: no progress line and no warnings\n"
    "  --list-params    print the settings most people touch and exit (needs only -f);\n"
    "                   --list-params all: every parameter, by group\n"
    "  -h, --help       print this help and exit\n"
    "\n"
    "The video is written to a temporary file next to OUT and renamed when complete:\n"
    "after a failure (a full disk too) or an interruption no OUT is left behind.\n"
    "A damaged IN is decoded as far as it goes; every decodable frame is kept, and a\n"
    "warning says what was lost (e.g. a recording that ends early).\n"
    "Exit status: 0 success, 1 runtime error, 2 usage or parameter error.\n";

namespace {

const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                "medium",    "slow",      "slower",   "veryslow", "placebo"};

// The values that need checking, one function each; `v` is the option's value.

std::pair<std::string, std::string> param_value(const std::string& nv) {
    const size_t eq = nv.find('=');
    if (eq == std::string::npos || eq == 0) usage_error("-p needs name=value, got '" + nv + "'");
    return {nv.substr(0, eq), nv.substr(eq + 1)};
}

int pass_value(const std::string& v) {
    if (v == "1") return 1;
    if (v == "2") return 2;
    if (v == "both" || v == "12" || v == "1,2") return 0;
    usage_error("--pass must be 1, 2 or both, got '" + v + "'");
}

int crf_value(const std::string& v) {
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || errno || n < 0 || n > 51) usage_error("--crf must be an integer 0..51, got '" + v + "'");
    return int(n);
}

std::string preset_value(const std::string& v) {
    if (std::find_if(std::begin(kPresets), std::end(kPresets), [&](const char* p) { return v == p; }) ==
        std::end(kPresets))
        usage_error("unknown --preset '" + v + "' (ultrafast superfast veryfast faster fast medium slow slower veryslow placebo)");
    return v;
}

bool tracks_coords_value(const std::string& v) {  // true: stabilized
    if (v == "input") return false;
    if (v == "stabilized") return true;
    usage_error("--tracks-coords must be input or stabilized, got '" + v + "'");
}

// One option argv[i] (advancing i past its value when it takes one).
class OptionReader {
public:
    OptionReader(int argc, char** argv, int& i) : argc_(argc), argv_(argv), i_(i), name_(argv[i]) {
        // --name=value form for long options
        if (name_.size() > 2 && name_[0] == '-' && name_[1] == '-') {
            const size_t eq = name_.find('=');
            if (eq != std::string::npos) {
                inline_value_ = name_.substr(eq + 1);
                name_ = name_.substr(0, eq);
                has_inline_ = true;
            }
        }
    }
    const std::string& name() const { return name_; }
    bool is(const char* a, const char* b = nullptr) const { return name_ == a || (b && name_ == b); }
    std::string value(const char* what) {
        if (has_inline_) return inline_value_;
        if (i_ + 1 >= argc_) usage_error(name_ + " needs " + what);
        return argv_[++i_];
    }
    // An optional word after the option (--list-params all, or --list-params=all):
    // true when it is there, false when the next argument is something else.
    bool optional_word(const char* word) {
        if (has_inline_) {
            if (inline_value_ != word) usage_error(name_ + " takes nothing or '" + word + "', got '" + inline_value_ + "'");
            return true;
        }
        if (i_ + 1 < argc_ && std::string(argv_[i_ + 1]) == word) return ++i_, true;
        return false;
    }
    // A switch given a value (--stats=0) is a mistake, not "on".
    bool flag() const {
        if (has_inline_) usage_error(name_ + " takes no value, got '" + name_ + "=" + inline_value_ + "'");
        return true;
    }

private:
    int argc_;
    char** argv_;
    int& i_;
    std::string name_, inline_value_;
    bool has_inline_ = false;
};

void parse_option(OptionReader& r, Options& o) {
    if (r.is("-h", "--help")) o.help = r.flag();
    else if (r.is("-q", "--quiet")) o.quiet = r.flag();
    else if (r.is("--list-params")) o.list_params = true, o.list_all = r.optional_word("all");
    else if (r.is("-f", "--plugin")) o.plugin = r.value("a plugin file");
    else if (r.is("-o", "--output")) o.output = r.value("an output file");
    else if (r.is("--log")) o.log = r.value("a log file");
    else if (r.is("--tracks")) {
        o.tracks = r.value("a tracks file");
        if (o.tracks.empty()) usage_error("--tracks needs a file name");
    } else if (r.is("--tracks-coords")) o.tracks_stabilized = tracks_coords_value(r.value("input or stabilized"));
    else if (r.is("--draw-tracks")) o.draw_tracks = r.flag();
    else if (r.is("--mask")) {
        o.mask = r.value("a mask file");
        if (o.mask.empty()) usage_error("--mask needs a file name");
    }
    else if (r.is("--stats")) o.stats = r.flag();
    else if (r.is("--packed")) o.packed = r.flag();
    else if (r.is("-p", "--param")) o.params.push_back(param_value(r.value("name=value")));
    else if (r.is("--pass")) o.pass = pass_value(r.value("1, 2 or both"));
    else if (r.is("--crf")) o.crf = crf_value(r.value("a number 0..51"));
    else if (r.is("--preset")) o.preset = preset_value(r.value("an x264 preset name"));
    else usage_error("unknown option '" + r.name() + "'");
}

}  // namespace

Options parse_args(int argc, char** argv) {
    Options o;
    bool have_input = false;
    bool options_done = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (options_done || a.empty() || a[0] != '-' || a == "-") {
            if (have_input) usage_error("more than one input given ('" + o.input + "' and '" + a + "')");
            o.input = a;
            have_input = true;
            continue;
        }
        if (a == "--") {
            options_done = true;
            continue;
        }
        OptionReader r(argc, argv, i);
        parse_option(r, o);
    }
    return o;
}

}  // namespace aerohost
