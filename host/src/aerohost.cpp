// aerohost — headless two-pass host for aerostab frame-filter plugins.
//
//   aerohost -f PLUGIN.so IN [-o OUT] [-p name=value]... [--log FILE]
//            [--pass 1|2|both] [--crf N] [--preset NAME] [--tracks FILE]
//            [--tracks-coords input|stabilized] [--draw-tracks] [--stats] [--packed]
//            [-q] [--list-params] [-h]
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
// 128+signal when interrupted. Every message starts with "aerohost: ".

#include "aerostab_plugin.h"
#include "media.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

const char* const kUsage =
    "Usage: aerohost -f PLUGIN.so IN [-o OUT] [-p name=value]... [--log FILE]\n"
    "                [--pass 1|2|both] [--crf N] [--preset NAME] [--tracks FILE]\n"
    "                [--tracks-coords input|stabilized] [--draw-tracks] [--stats] [--packed]\n"
    "                [-q] [--list-params] [-h]\n"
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
    "  --stats          at the end of each pass print one line per stage to stderr:\n"
    "                   [stats] pass=P stage=NAME frames=N ms_per_frame=X.XXX\n"
    "                   host stages decode (demux+decode), convert (pixel format\n"
    "                   conversion, 0 when none), plugin (inside analyze_frame/\n"
    "                   render_frame), encode (pass 2: encoder and muxer), then the\n"
    "                   plugin's own stages (its read-only parameter stage_times), if any\n"
    "  --packed         convert every frame to BGR24 and back, even a planar YUV\n"
    "                   source (the path of older plugins; for comparison)\n"
    "  -q               quiet: no progress line and no warnings\n"
    "  --list-params    print the plugin's parameters and exit (needs only -f)\n"
    "  -h, --help       print this help and exit\n"
    "\n"
    "The video is written to a temporary file next to OUT and renamed when complete:\n"
    "after a failure (a full disk too) or an interruption no OUT is left behind.\n"
    "A damaged IN is decoded as far as it goes; every decodable frame is kept, and a\n"
    "warning says what was lost (e.g. a recording that ends early).\n"
    "Exit status: 0 success, 1 runtime error, 2 usage or parameter error.\n";

const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                "medium",    "slow",      "slower",   "veryslow", "placebo"};

// Any failure: message (without the "aerohost: " prefix) and exit status.
struct Failure {
    int code;
    std::string message;
};
[[noreturn]] void usage_error(const std::string& m) { throw Failure{2, m}; }
[[noreturn]] void runtime_error(const std::string& m) { throw Failure{1, m}; }

// ---------------------------------------------------------------------------
// Signals: the first SIGINT/SIGTERM asks the frame loops to stop (they throw,
// and the temporary output is removed on the way out); a second one removes
// the temporary file from the handler and exits at once.

volatile sig_atomic_t g_signal = 0;
char g_temp_path[4096] = "";

extern "C" void on_signal(int sig) {
    if (g_signal) {
        if (g_temp_path[0]) unlink(g_temp_path);
        _exit(128 + sig);
    }
    g_signal = sig;
}

void install_signal_handlers() {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    // Past a file size limit (ulimit -f) a write fails with EFBIG instead of
    // killing us, so the failure is reported and the temporary file removed.
    signal(SIGXFSZ, SIG_IGN);
}

void check_interrupted() {
    if (g_signal) throw Failure{128 + int(g_signal), std::string("interrupted by signal ") + std::to_string(g_signal)};
}

// The output under construction: removed unless committed.
class TempFile {
public:
    explicit TempFile(std::string path) : path_(std::move(path)) {
        if (path_.size() < sizeof g_temp_path) std::strcpy(g_temp_path, path_.c_str());
    }
    ~TempFile() {
        g_temp_path[0] = '\0';
        if (!committed_) unlink(path_.c_str());
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    const std::string& path() const { return path_; }
    void commit(const std::string& final_path) {
        if (std::rename(path_.c_str(), final_path.c_str()) != 0)
            runtime_error("cannot rename '" + path_ + "' to '" + final_path + "': " + std::strerror(errno));
        committed_ = true;
        g_temp_path[0] = '\0';
    }

private:
    std::string path_;
    bool committed_ = false;
};

// ---------------------------------------------------------------------------
// Command line

struct Options {
    std::string plugin;
    std::string input;
    std::string output;
    std::string log;
    std::vector<std::pair<std::string, std::string>> params;
    int pass = 0;  // 0 = both
    int crf = 18;
    std::string preset = "medium";
    bool quiet = false;
    std::string tracks;             // --tracks FILE
    bool tracks_stabilized = false; // --tracks-coords stabilized
    bool draw_tracks = false;
    bool stats = false;             // --stats
    bool packed = false;            // --packed
    bool list_params = false;
    bool help = false;
};

Options parse_args(int argc, char** argv) {
    Options o;
    bool have_input = false;
    bool options_done = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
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
        // --name=value form for long options
        std::string inline_value;
        bool has_inline = false;
        if (a.size() > 2 && a[0] == '-' && a[1] == '-') {
            size_t eq = a.find('=');
            if (eq != std::string::npos) {
                inline_value = a.substr(eq + 1);
                a = a.substr(0, eq);
                has_inline = true;
            }
        }
        auto value = [&](const char* what) -> std::string {
            if (has_inline) return inline_value;
            if (i + 1 >= argc) usage_error(a + " needs " + what);
            return argv[++i];
        };
        // A switch given a value (--stats=0) is a mistake, not "on".
        auto flag = [&]() {
            if (has_inline) usage_error(a + " takes no value, got '" + a + "=" + inline_value + "'");
            return true;
        };
        if (a == "-h" || a == "--help") o.help = flag();
        else if (a == "-q" || a == "--quiet") o.quiet = flag();
        else if (a == "--list-params") o.list_params = flag();
        else if (a == "-f" || a == "--plugin") o.plugin = value("a plugin file");
        else if (a == "-o" || a == "--output") o.output = value("an output file");
        else if (a == "--log") o.log = value("a log file");
        else if (a == "--tracks") {
            o.tracks = value("a tracks file");
            if (o.tracks.empty()) usage_error("--tracks needs a file name");
        } else if (a == "--tracks-coords") {
            const std::string v = value("input or stabilized");
            if (v == "input") o.tracks_stabilized = false;
            else if (v == "stabilized") o.tracks_stabilized = true;
            else usage_error("--tracks-coords must be input or stabilized, got '" + v + "'");
        } else if (a == "--draw-tracks") o.draw_tracks = flag();
        else if (a == "--stats") o.stats = flag();
        else if (a == "--packed") o.packed = flag();
        else if (a == "-p" || a == "--param") {
            std::string nv = value("name=value");
            size_t eq = nv.find('=');
            if (eq == std::string::npos || eq == 0) usage_error("-p needs name=value, got '" + nv + "'");
            o.params.emplace_back(nv.substr(0, eq), nv.substr(eq + 1));
        } else if (a == "--pass") {
            std::string v = value("1, 2 or both");
            if (v == "1") o.pass = 1;
            else if (v == "2") o.pass = 2;
            else if (v == "both" || v == "12" || v == "1,2") o.pass = 0;
            else usage_error("--pass must be 1, 2 or both, got '" + v + "'");
        } else if (a == "--crf") {
            std::string v = value("a number 0..51");
            char* end = nullptr;
            errno = 0;
            long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end || errno || n < 0 || n > 51)
                usage_error("--crf must be an integer 0..51, got '" + v + "'");
            o.crf = int(n);
        } else if (a == "--preset") {
            std::string v = value("an x264 preset name");
            if (std::find_if(std::begin(kPresets), std::end(kPresets), [&](const char* p) { return v == p; }) ==
                std::end(kPresets))
                usage_error("unknown --preset '" + v + "' (ultrafast superfast veryfast faster fast medium slow slower veryslow placebo)");
            o.preset = v;
        } else {
            usage_error("unknown option '" + a + "'");
        }
    }
    return o;
}

// ---------------------------------------------------------------------------
// Paths

std::string base_name(const std::string& p) {
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

std::string dir_name(const std::string& p) {  // "" for a bare name, else with the trailing '/'
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? std::string() : p.substr(0, s + 1);
}

std::string extension(const std::string& p) {  // ".mp4", or "" (a leading dot is no extension)
    std::string b = base_name(p);
    size_t d = b.find_last_of('.');
    return d == std::string::npos || d == 0 ? std::string() : b.substr(d);
}

std::string strip_extension(const std::string& name) {
    size_t d = name.find_last_of('.');
    return d == std::string::npos || d == 0 ? name : name.substr(0, d);
}

// ---------------------------------------------------------------------------
// Plugin

const char* status_name(aerostab_status s) {
    switch (s) {
    case AEROSTAB_OK: return "OK";
    case AEROSTAB_ERR_INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case AEROSTAB_ERR_STATE: return "STATE";
    case AEROSTAB_ERR_UNKNOWN_PARAM: return "UNKNOWN_PARAM";
    case AEROSTAB_ERR_BAD_VALUE: return "BAD_VALUE";
    case AEROSTAB_ERR_IO: return "IO";
    case AEROSTAB_ERR_LOG: return "LOG";
    case AEROSTAB_ERR_INTERNAL: return "INTERNAL";
    case AEROSTAB_ERR_WRONG_FRAME: return "WRONG_FRAME";
    }
    return "unknown status";
}

// The plugin library. It is never dlclose()d: a plugin built on OpenCV may
// leave thread pools and TLS destructors behind that must not outlive its code.
class Plugin {
public:
    explicit Plugin(const std::string& path) : path_(path) {
        std::string p = path.find('/') == std::string::npos ? "./" + path : path;
        dlerror();
        void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* e = dlerror();
            runtime_error("cannot load plugin '" + path + "': " + (e ? e : "dlopen failed"));
        }
        dlerror();
        void* sym = dlsym(handle, AEROSTAB_ENTRY_SYMBOL);
        if (!sym) {
            const char* e = dlerror();
            runtime_error("'" + path + "' is not an aerostab plugin: no symbol " AEROSTAB_ENTRY_SYMBOL " (" +
                          (e ? e : "dlsym failed") + ")");
        }
        auto entry = reinterpret_cast<aerostab_get_api_fn>(sym);
        api_ = entry(AEROSTAB_ABI_VERSION);
        if (!api_)
            runtime_error("plugin '" + path + "' does not support ABI version " +
                          std::to_string(AEROSTAB_ABI_VERSION) + " (" AEROSTAB_ENTRY_SYMBOL
                          " returned NULL): the plugin and aerohost were built for different ABI versions");
        if (api_->abi_version != AEROSTAB_ABI_VERSION)
            runtime_error("plugin '" + path + "' has ABI version " + std::to_string(api_->abi_version) +
                          ", aerohost needs " + std::to_string(AEROSTAB_ABI_VERSION));
        // The table of the first release ends at get_objects; later members are optional.
        if (api_->struct_size < offsetof(aerostab_api, get_objects))
            runtime_error("plugin '" + path + "' has a function table of " + std::to_string(api_->struct_size) +
                          " bytes, aerohost needs " + std::to_string(offsetof(aerostab_api, get_objects)));
        const void* fns[] = {
            reinterpret_cast<const void*>(api_->version_string), reinterpret_cast<const void*>(api_->create),
            reinterpret_cast<const void*>(api_->destroy),        reinterpret_cast<const void*>(api_->param_count),
            reinterpret_cast<const void*>(api_->param_info),     reinterpret_cast<const void*>(api_->set_param),
            reinterpret_cast<const void*>(api_->get_param),      reinterpret_cast<const void*>(api_->begin_analysis),
            reinterpret_cast<const void*>(api_->analyze_frame),  reinterpret_cast<const void*>(api_->end_analysis),
            reinterpret_cast<const void*>(api_->begin_render),   reinterpret_cast<const void*>(api_->render_frame),
            reinterpret_cast<const void*>(api_->end_render),     reinterpret_cast<const void*>(api_->last_error)};
        for (const void* f : fns)
            if (!f) runtime_error("plugin '" + path + "' has an incomplete function table (a NULL entry)");
    }
    const aerostab_api& api() const { return *api_; }
    const std::string& path() const { return path_; }
    bool has_get_objects() const { return AEROSTAB_API_HAS(api_, get_objects); }
    // The planar formats of the media library that the plugin takes (none
    // for a plugin without supports_pixfmt: packed BGR24 only).
    std::vector<media::PixelFormat> planar_formats() const;
    bool has_param(const std::string& name) const {
        const int n = api_->param_count();
        for (int i = 0; i < n; ++i) {
            aerostab_param_info pi;
            std::memset(&pi, 0, sizeof pi);
            if (api_->param_info(i, &pi) == AEROSTAB_OK && pi.name && name == pi.name) return true;
        }
        return false;
    }

private:
    std::string path_;
    const aerostab_api* api_ = nullptr;
};

// media's planar formats and the ABI's.
const std::pair<media::PixelFormat, aerostab_pixfmt> kPlanar[] = {
    {media::PixelFormat::YUV420P, AEROSTAB_PIX_YUV420P},     {media::PixelFormat::YUV422P, AEROSTAB_PIX_YUV422P},
    {media::PixelFormat::YUV444P, AEROSTAB_PIX_YUV444P},     {media::PixelFormat::YUV420P10, AEROSTAB_PIX_YUV420P10},
    {media::PixelFormat::YUV422P10, AEROSTAB_PIX_YUV422P10}, {media::PixelFormat::YUV444P10, AEROSTAB_PIX_YUV444P10},
};

aerostab_pixfmt abi_format(media::PixelFormat f) {
    for (const auto& p : kPlanar)
        if (p.first == f) return p.second;
    return AEROSTAB_PIX_BGR24;
}

std::vector<media::PixelFormat> Plugin::planar_formats() const {
    std::vector<media::PixelFormat> r;
    if (!AEROSTAB_API_HAS(api_, supports_pixfmt)) return r;
    for (const auto& p : kPlanar)
        if (api_->supports_pixfmt(p.second)) r.push_back(p.first);
    return r;
}

class Instance {
public:
    explicit Instance(const Plugin& plugin) : api_(plugin.api()) {
        inst_ = api_.create();
        if (!inst_) runtime_error("plugin '" + plugin.path() + "' could not create an instance: " + error_text(nullptr));
        if (AEROSTAB_API_HAS(&api_, set_host_flags)) api_.set_host_flags(inst_, AEROSTAB_HOST_SIZED_STRUCTS);  // our structs carry struct_size
    }
    ~Instance() { api_.destroy(inst_); }
    Instance(const Instance&) = delete;
    Instance& operator=(const Instance&) = delete;

    aerostab_instance* get() const { return inst_; }
    const aerostab_api& api() const { return api_; }
    std::string error_text(const aerostab_instance* i) const {
        const char* e = api_.last_error(i);
        return e && *e ? e : "(no message)";
    }
    // Turns a failed call into a Failure naming the call.
    void check(aerostab_status st, const std::string& call, int code = 1) const {
        if (st == AEROSTAB_OK) return;
        throw Failure{code, "plugin failed in " + call + ": " + error_text(inst_) + " [" + status_name(st) + "]"};
    }
    void set_param(const std::string& name, const std::string& value, bool from_user) const {
        aerostab_status st = api_.set_param(inst_, name.c_str(), value.c_str());
        if (st == AEROSTAB_OK) return;
        const std::string what = from_user ? "-p " + name + "=" + value : "parameter " + name + "=" + value;
        throw Failure{from_user ? 2 : 1, what + ": " + error_text(inst_) + " [" + status_name(st) + "]"};
    }

private:
    const aerostab_api& api_;
    aerostab_instance* inst_ = nullptr;
};

std::string format_number(double v, bool integer) {
    char buf[64];
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    if (integer) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

void list_params(const Plugin& plugin) {
    const aerostab_api& api = plugin.api();
    struct Row {
        std::string name, type, def, range, help;
    };
    std::vector<Row> rows;
    rows.push_back({"NAME", "TYPE", "DEFAULT", "RANGE/CHOICES", "HELP"});
    const int n = api.param_count();
    for (int i = 0; i < n; ++i) {
        aerostab_param_info pi;
        std::memset(&pi, 0, sizeof pi);
        aerostab_status st = api.param_info(i, &pi);
        if (st != AEROSTAB_OK)
            runtime_error("plugin failed in param_info(" + std::to_string(i) + "): " + api.last_error(nullptr));
        Row r;
        r.name = pi.name ? pi.name : "?";
        r.def = pi.default_value ? pi.default_value : "";
        if (r.def.empty()) r.def = "\"\"";
        r.help = pi.help ? pi.help : "";
        switch (pi.type) {
        case AEROSTAB_PARAM_INT:
            r.type = "int";
            r.range = format_number(pi.min_value, true) + ".." + format_number(pi.max_value, true);
            break;
        case AEROSTAB_PARAM_DOUBLE:
            r.type = "double";
            r.range = format_number(pi.min_value, false) + ".." + format_number(pi.max_value, false);
            break;
        case AEROSTAB_PARAM_BOOL:
            r.type = "bool";
            r.range = "0|1";
            break;
        case AEROSTAB_PARAM_ENUM:
            r.type = "enum";
            r.range = pi.choices ? pi.choices : "";
            break;
        case AEROSTAB_PARAM_STRING:
            r.type = "string";
            r.range = "-";
            break;
        default:
            r.type = "?";
            r.range = "-";
        }
        rows.push_back(r);
    }
    size_t w[4] = {0, 0, 0, 0};
    for (const Row& r : rows) {
        w[0] = std::max(w[0], r.name.size());
        w[1] = std::max(w[1], r.type.size());
        w[2] = std::max(w[2], r.def.size());
        w[3] = std::max(w[3], r.range.size());
    }
    std::printf("Parameters of %s (%s):\n", plugin.path().c_str(), api.version_string ? api.version_string() : "");
    for (const Row& r : rows)
        std::printf("  %-*s  %-*s  %-*s  %-*s  %s\n", int(w[0]), r.name.c_str(), int(w[1]), r.type.c_str(), int(w[2]),
                    r.def.c_str(), int(w[3]), r.range.c_str(), r.help.c_str());
    std::printf("Set with -p NAME=VALUE. aerohost sets \"log\" itself (see --log).\n");
}

// ---------------------------------------------------------------------------
// Progress line on stderr

class Progress {
public:
    Progress(bool enabled, int pass, int64_t total)
        : enabled_(enabled), pass_(pass), total_(total), start_(Clock::now()), last_(start_) {}

    void tick(int64_t n) {
        if (!enabled_) return;
        auto now = Clock::now();
        if (now - last_ < std::chrono::milliseconds(250)) return;
        last_ = now;
        draw(n, now);
    }
    void done(int64_t n) {  // once; later calls do nothing
        if (!enabled_ || finished_) return;
        finished_ = true;
        draw(n, Clock::now());
        std::fputc('\n', stderr);
        std::fflush(stderr);
    }

private:
    using Clock = std::chrono::steady_clock;
    void draw(int64_t n, Clock::time_point now) {
        const double secs = std::chrono::duration<double>(now - start_).count();
        const double fps = secs > 0 ? n / secs : 0.0;
        char line[160];
        int len = std::snprintf(line, sizeof line, "pass %d/2  frame %lld", pass_, (long long)n);
        if (total_ > 0) len += std::snprintf(line + len, sizeof line - len, "/%lld", (long long)total_);
        len += std::snprintf(line + len, sizeof line - len, "  %.1f fps", fps);
        if (total_ > 0 && fps > 0) {
            const long rem = long(std::max<int64_t>(0, total_ - n) / fps + 0.5);
            len += std::snprintf(line + len, sizeof line - len, "  ETA %ld:%02ld", rem / 60, rem % 60);
        }
        // blank out what a longer previous line left
        const int pad = std::max(0, shown_ - len);
        std::fprintf(stderr, "\r%s%*s", line, pad, "");
        std::fflush(stderr);
        shown_ = len;
    }
    bool enabled_;
    int pass_;
    int64_t total_;
    Clock::time_point start_, last_;
    int shown_ = 0;
    bool finished_ = false;
};

// ---------------------------------------------------------------------------

void report_warnings(const Options& o, const std::vector<std::string>& w, int pass) {
    if (o.quiet || w.empty()) return;
    const size_t shown = std::min<size_t>(w.size(), 10);
    for (size_t i = 0; i < shown; ++i)
        std::fprintf(stderr, "aerohost: warning (pass %d): %s: %s\n", pass, o.input.c_str(), w[i].c_str());
    if (w.size() > shown)
        std::fprintf(stderr, "aerohost: warning (pass %d): %s: %zu more warnings\n", pass, o.input.c_str(),
                     w.size() - shown);
}

// planar: the planar formats to take as they are (the others are decoded to BGR24).
std::unique_ptr<media::VideoReader> open_input(const std::string& in, const std::vector<media::PixelFormat>& planar) {
    std::unique_ptr<media::VideoReader> r;
    try {
        r.reset(new media::VideoReader(in, media::PixelFormat::BGR24, planar));
    } catch (const media::Error& e) {
        runtime_error(e.what());
    }
    const media::VideoInfo& vi = r->info();
    if (vi.still_image)
        runtime_error("'" + in + "' is a still image (" + vi.codec_name + ", read by the " + vi.format_name +
                      " demuxer), not a video");
    return r;
}

// frames: the count the plugin is told (a hint for pass 1: the container's
// claim, which a damaged file may not live up to; for pass 2 the exact count
// of pass 1 in this process, or -1: the log knows it).
aerostab_stream_info stream_info(const media::VideoReader& reader, int64_t frames) {
    const media::VideoInfo& vi = reader.info();
    aerostab_stream_info si;
    std::memset(&si, 0, sizeof si);
    si.width = vi.width;
    si.height = vi.height;
    si.pixfmt = abi_format(reader.format());
    if (vi.frame_rate.num > 0 && vi.frame_rate.den > 0) {
        si.fps_num = vi.frame_rate.num;
        si.fps_den = vi.frame_rate.den;
    }
    si.frame_count = frames;
    si.struct_size = sizeof si;
    // AVColorRange 2 = JPEG (full); AVChromaLocation 1..6 = left, center, topleft,
    // top, bottomleft, bottom (the ABI's order, from 0); unspecified = left, the
    // MPEG-2/H.264/HEVC default (MJPEG's decoder says "center" itself).
    si.color_range = vi.color_range == 2 ? AEROSTAB_RANGE_FULL : AEROSTAB_RANGE_LIMITED;
    si.chroma_siting = vi.chroma_location >= 1 && vi.chroma_location <= 6 ? vi.chroma_location - 1 : AEROSTAB_CHROMA_LEFT;
    return si;
}

aerostab_frame make_frame(media::Frame& f, int64_t first_pts, const media::VideoInfo& vi) {
    aerostab_frame af;
    std::memset(&af, 0, sizeof af);
    af.width = f.width;
    af.height = f.height;
    af.pixfmt = abi_format(f.format);
    if (media::is_planar(f.format)) {
        for (int i = 0; i < 3; ++i) {
            af.planes[i] = f.planes[i];
            af.plane_stride[i] = f.plane_stride[i];
        }
    } else {
        af.stride = f.stride;
        af.data = f.data.data();
    }
    af.index = f.index;
    af.timestamp = double(f.pts - first_pts) * vi.time_base.value();  // seconds from the first frame
    af.struct_size = sizeof af;
    return af;
}

// --stats: time per stage, summed over a pass (steady_clock).
struct StageTimes {
    using Clock = std::chrono::steady_clock;
    double decode = 0, convert = 0, plugin = 0, encode = 0;  // seconds
    static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
};

void print_stage(int pass, const std::string& name, int64_t frames, double total_ms) {
    std::fprintf(stderr, "[stats] pass=%d stage=%s frames=%lld ms_per_frame=%.3f\n", pass, name.c_str(),
                 (long long)frames, frames > 0 ? total_ms / double(frames) : 0.0);
}

// The plugin's read-only parameter stage_times ("frames=N name=total_ms
// ..."); "" when it has none (an older plugin: host stages only).
std::string plugin_stage_times(const Instance& inst) {
    std::vector<char> buf(4096);
    aerostab_status st = inst.api().get_param(inst.get(), "stage_times", buf.data(), buf.size());
    if (st == AEROSTAB_ERR_BAD_VALUE) {  // too small a buffer, most likely
        buf.resize(1 << 16);
        st = inst.api().get_param(inst.get(), "stage_times", buf.data(), buf.size());
    }
    return st == AEROSTAB_OK ? std::string(buf.data()) : std::string();
}

// The host's stages, then the plugin's (`plugin_text`, from plugin_stage_times).
void print_stats(int pass, int64_t frames, const StageTimes& t, const std::string& plugin_text) {
    print_stage(pass, "decode", frames, t.decode * 1e3);
    print_stage(pass, "convert", frames, t.convert * 1e3);
    print_stage(pass, "plugin", frames, t.plugin * 1e3);
    if (pass == 2) print_stage(pass, "encode", frames, t.encode * 1e3);
    std::vector<std::pair<std::string, double>> stages;
    int64_t n = frames;
    const std::string& text = plugin_text;
    size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        size_t j = i;
        while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        const std::string tok = text.substr(i, j - i);
        i = j;
        const size_t eq = tok.find('=');
        if (eq == std::string::npos || eq == 0) continue;
        char* end = nullptr;
        const std::string value = tok.substr(eq + 1);
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end || !std::isfinite(v)) continue;  // not a number: not a stage
        if (tok.compare(0, eq, "frames") == 0) n = static_cast<int64_t>(v);
        else stages.emplace_back(tok.substr(0, eq), v);
    }
    for (const auto& [name, ms] : stages) print_stage(pass, name, n, ms);
}

// What a pass decoded: the frame count and where the video ended.
struct Decoded {
    int64_t frames = 0;
    double end = 0.0;  // seconds from the stream's start to the end of the last frame

    void add(const media::Frame& f, const media::VideoInfo& vi) {
        ++frames;
        double dur = double(f.duration) * vi.time_base.value();
        if (dur <= 0 && vi.frame_rate.num > 0 && vi.frame_rate.den > 0) dur = 1.0 / vi.frame_rate.value();
        end = std::max(end, double(f.pts) * vi.time_base.value() - vi.start_time + dur);
    }
};

// What was lost, measured against what the container promised; "" when
// nothing was (or the container does not say).
std::string loss_report(const media::VideoInfo& vi, const Decoded& d) {
    const double frame_s = vi.frame_rate.num > 0 && vi.frame_rate.den > 0 ? 1.0 / vi.frame_rate.value() : 0.04;
    const double tolerance = std::max(1.5 * frame_s, 0.05);
    const bool known_count = vi.frame_count > 0;
    const bool short_time = vi.video_duration > 0 && d.end < vi.video_duration - tolerance;
    const bool short_count = known_count && d.frames < vi.frame_count;
    char buf[256];
    if (short_time) {
        const std::string count = known_count ? std::to_string(d.frames) + " of " + std::to_string(vi.frame_count)
                                              : std::to_string(d.frames);
        std::snprintf(buf, sizeof buf, "input ends early: %s frames decoded (container says %.2f s, last frame ends at %.2f s)",
                      count.c_str(), vi.video_duration, d.end);
        return buf;
    }
    if (short_count) {
        std::snprintf(buf, sizeof buf, "%lld of %lld frames decoded: %lld could not be decoded (damaged data)",
                      (long long)d.frames, (long long)vi.frame_count, (long long)(vi.frame_count - d.frames));
        return buf;
    }
    return "";
}

void report_loss(const Options& o, const media::VideoInfo& vi, const Decoded& d) {
    const std::string loss = loss_report(vi, d);
    if (!o.quiet && !loss.empty()) std::fprintf(stderr, "aerohost: warning: %s: %s\n", o.input.c_str(), loss.c_str());
}

// Pass 1: every frame, in order, to analyze_frame; end_analysis writes the log.
Decoded run_pass1(const Options& o, const Instance& inst, media::VideoReader& reader) {
    const aerostab_api& api = inst.api();
    const media::VideoInfo& vi = reader.info();
    const aerostab_stream_info si = stream_info(reader, vi.frame_count > 0 ? vi.frame_count : -1);
    inst.check(api.begin_analysis(inst.get(), &si), "begin_analysis");

    Progress progress(!o.quiet && isatty(2), 1, si.frame_count);
    media::Frame f;
    Decoded d;
    StageTimes times;
    int64_t first_pts = 0;
    try {
        for (;;) {
            auto t0 = StageTimes::Clock::now();
            if (!reader.read(f)) {
                times.decode += StageTimes::since(t0);
                break;
            }
            times.decode += StageTimes::since(t0);
            check_interrupted();
            if (d.frames == 0) first_pts = f.pts;
            aerostab_frame af = make_frame(f, first_pts, vi);
            t0 = StageTimes::Clock::now();
            const aerostab_status st = api.analyze_frame(inst.get(), &af);
            times.plugin += StageTimes::since(t0);
            inst.check(st, "analyze_frame (frame " + std::to_string(d.frames) + ")");
            d.add(f, vi);
            progress.tick(d.frames);
        }
    } catch (const media::Error& e) {
        progress.done(d.frames);
        runtime_error(e.what());
    } catch (const Failure&) {
        progress.done(d.frames);
        throw;
    }
    progress.done(d.frames);
    check_interrupted();
    if (d.frames == 0) runtime_error("no frame could be decoded from '" + o.input + "'");
    inst.check(api.end_analysis(inst.get()), "end_analysis");
    if (o.stats) {
        times.convert = reader.convert_seconds();
        times.decode -= times.convert;  // the reader's conversion is timed inside read()
        print_stats(1, d.frames, times, plugin_stage_times(inst));
    }
    char summary[512];
    if (!o.quiet && api.get_param(inst.get(), "analysis_summary", summary, sizeof summary) == AEROSTAB_OK)
        std::fprintf(stderr, "aerohost: pass 1: %s\n", summary);
    report_warnings(o, reader.warnings(), 1);
    report_loss(o, vi, d);
    return d;
}

// "cannot write output 'OUT' (...): WHY (CALL)" for a failed write of the
// temporary file, with a hint when the disk or a size limit is the cause.
std::string write_failure(const media::Error& e, const std::string& out, const std::string& temp) {
    std::string why = e.what();
    const std::string prefix = "cannot write '" + temp + "': ";
    if (why.compare(0, prefix.size(), prefix) == 0) why = why.substr(prefix.size());
    std::string m = "cannot write output '" + out + "' (temporary file '" + temp + "', removed): " + why;
    const int err = e.system_errno();
    if (err == ENOSPC || err == EDQUOT) m += "; the disk is full";
    else if (err == EFBIG) m += "; the file size limit (ulimit -f) or the file system's maximum was reached";
    return m;
}

// Pass 2: render every frame and encode it into `temp` (renamed by the caller).
// `expected`: the frames pass 1 decoded (-1 when pass 1 ran in another
// process: then the log's count, from the plugin's "log_frames", not the
// container's, which a damaged file does not live up to); pass 2 must meet
// exactly that many frames. Decode warnings are reported by pass 1 when it
// ran (pass 2 meets the same ones).
Decoded run_pass2(const Options& o, const Instance& inst, media::VideoReader& reader, const TempFile& temp,
                  const std::string& out, int64_t expected, const std::string& log) {
    const aerostab_api& api = inst.api();
    const media::VideoInfo& vi = reader.info();
    const bool pass1_here = expected >= 0;
    const aerostab_stream_info si = stream_info(reader, expected);
    inst.check(api.begin_render(inst.get(), &si), "begin_render");
    if (!pass1_here) {
        char buf[64] = "";
        char* end = nullptr;
        if (api.get_param(inst.get(), "log_frames", buf, sizeof buf) == AEROSTAB_OK) {
            const long long n = std::strtoll(buf, &end, 10);
            if (end != buf && *end == '\0' && n > 0) expected = n;
        }
        // A plugin without log_frames: it refuses frames past its log itself.
    }

    const bool planar = media::is_planar(reader.format());
    media::WriterOptions wo;
    wo.width = vi.width;
    wo.height = vi.height;
    wo.format = reader.format();
    wo.time_base = vi.time_base;  // the input's: pts pass through unchanged
    wo.frame_rate = vi.frame_rate;
    wo.crf = o.crf;
    wo.preset = o.preset;
    if (vi.has_audio) wo.copy_audio_from = o.input;
    media::keep_picture_properties(vi, wo);

    const auto differs = [&](int64_t got) {
        const std::string count = std::string(got > expected ? "more than " : "") +
                                  std::to_string(got > expected ? expected : got);
        if (pass1_here)
            runtime_error("pass 2 decoded " + count + " frames of '" + o.input + "', pass 1 decoded " +
                          std::to_string(expected) + ": the decoder does not give the same frames twice on this damaged input");
        runtime_error("pass 2 decoded " + count + " frames of '" + o.input + "', but the log '" + log + "' has " +
                      std::to_string(expected) + ": the log was made from another clip (or another version of it)");
    };
    std::unique_ptr<media::VideoWriter> writer;
    Progress progress(!o.quiet && isatty(2), 2, expected);
    Decoded d;
    StageTimes times;
    std::string plugin_text;
    int64_t first_pts = 0, last_pts = 0, adjusted = 0;
    bool writing = true;  // tells which side a media::Error came from
    try {
        writer.reset(new media::VideoWriter(temp.path(), wo));
        if (!o.quiet)
            for (const std::string& w : writer->warnings()) std::fprintf(stderr, "aerohost: warning: %s\n", w.c_str());
        const int stride = vi.width * 3;
        std::vector<uint8_t> buf(planar ? 0 : size_t(stride) * size_t(vi.height));
        media::Frame f;
        for (;;) {
            // decode
            writing = false;
            auto t0 = StageTimes::Clock::now();
            const bool got = reader.read(f);
            times.decode += StageTimes::since(t0);
            if (!got) break;
            writing = true;
            check_interrupted();
            const int64_t n = d.frames;
            if (expected >= 0 && n >= expected) differs(n + 1);
            if (n == 0) first_pts = f.pts;
            // process: planar frames are rendered straight into the encoder's input frame
            aerostab_frame in = make_frame(f, first_pts, vi);
            aerostab_frame outf = in;
            if (planar) {
                const media::VideoWriter::Planes p = writer->next_planes();
                for (int i = 0; i < 3; ++i) {
                    outf.planes[i] = p.data[i];
                    outf.plane_stride[i] = p.stride[i];
                }
            } else {
                outf.stride = stride;
                outf.data = buf.data();
            }
            t0 = StageTimes::Clock::now();
            const aerostab_status st = api.render_frame(inst.get(), &in, &outf);
            times.plugin += StageTimes::since(t0);
            inst.check(st, "render_frame (frame " + std::to_string(n) + ")");
            // encode
            int64_t pts = f.pts;
            if (n > 0 && pts <= last_pts) {  // damaged timestamps: the encoder needs them increasing
                pts = last_pts + 1;
                ++adjusted;
            }
            t0 = StageTimes::Clock::now();
            if (planar) writer->write_planes(pts, f.duration);
            else writer->write(buf.data(), stride, pts, f.duration);
            times.encode += StageTimes::since(t0);
            last_pts = pts;
            d.add(f, vi);
            progress.tick(d.frames);
        }
        writing = true;
        progress.done(d.frames);
        check_interrupted();
        if (d.frames == 0) runtime_error("no frame could be decoded from '" + o.input + "'");
        if (expected >= 0 && d.frames != expected) differs(d.frames);
        if (o.stats) {
            times.convert = reader.convert_seconds() + writer->convert_seconds();
            times.decode -= reader.convert_seconds();  // timed inside read() and write()
            times.encode -= writer->convert_seconds();
        }
        if (o.stats) plugin_text = plugin_stage_times(inst);  // after the render loop, before end_render
        inst.check(api.end_render(inst.get()), "end_render");
        const auto t0 = StageTimes::Clock::now();
        writer->finish();
        times.encode += StageTimes::since(t0);  // the encoder's flush is encoding too
    } catch (const media::Error& e) {
        progress.done(d.frames);
        if (writing) runtime_error(write_failure(e, out, temp.path()));
        runtime_error(e.what());
    } catch (const Failure&) {
        progress.done(d.frames);
        throw;
    }
    if (o.stats) print_stats(2, d.frames, times, plugin_text);
    if (!pass1_here) {  // pass 1 did not run here: report what it would have
        report_warnings(o, reader.warnings(), 2);
        report_loss(o, vi, d);
    }
    if (adjusted && !o.quiet)
        std::fprintf(stderr, "aerohost: warning: %lld frames of '%s' had non-increasing timestamps; moved by 1 tick\n",
                     (long long)adjusted, o.input.c_str());
    return d;
}

// --tracks: every frame's objects in MOTChallenge text, written beside the
// target and renamed, so a failure never leaves a partial file.
void write_tracks(const Options& o, const Instance& inst, int64_t frames) {
    const aerostab_api& api = inst.api();
    const std::string tmp = o.tracks + ".tmp-" + std::to_string(getpid());
    FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) runtime_error("cannot write tracks '" + o.tracks + "': " + std::strerror(errno));
    std::vector<aerostab_object> buf(16);
    const int32_t coords = o.tracks_stabilized ? AEROSTAB_COORDS_STABILIZED : AEROSTAB_COORDS_INPUT;
    long long lines = 0;
    try {
        for (int64_t k = 0; k < frames; ++k) {
            size_t count = 0;
            inst.check(api.get_objects(inst.get(), k, coords, nullptr, 0, &count), "get_objects (frame " + std::to_string(k) + ")");
            if (count > buf.size()) buf.resize(count);
            if (count)
                inst.check(api.get_objects(inst.get(), k, coords, buf.data(), buf.size(), &count),
                           "get_objects (frame " + std::to_string(k) + ")");
            for (size_t i = 0; i < count; ++i) {
                const aerostab_object& b = buf[i];
                // MOTChallenge is 1-based: a box from the left edge of pixel column 0 has left = 1.
                std::fprintf(f, "%lld,%d,%.2f,%.2f,%.2f,%.2f,%.3f,-1,-1,-1\n", (long long)(k + 1), b.track_id, b.x + 1.0,
                             b.y + 1.0, b.w, b.h, b.confidence);
                ++lines;
            }
        }
    } catch (...) {
        std::fclose(f);
        std::remove(tmp.c_str());
        throw;
    }
    const bool bad = std::ferror(f) != 0;
    if (std::fclose(f) != 0 || bad) {
        std::remove(tmp.c_str());
        runtime_error("cannot write tracks '" + o.tracks + "' (disk full?)");
    }
    if (std::rename(tmp.c_str(), o.tracks.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        runtime_error("cannot write tracks '" + o.tracks + "': " + why);
    }
    (void)lines;
}

void check_input(const std::string& in) {
    struct stat sb;
    if (stat(in.c_str(), &sb) != 0) {
        if (errno == ENOENT) runtime_error("input '" + in + "' does not exist");
        runtime_error("cannot read input '" + in + "': " + std::strerror(errno));
    }
    if (S_ISDIR(sb.st_mode)) runtime_error("input '" + in + "' is a directory");
    if (S_ISREG(sb.st_mode) && sb.st_size == 0) runtime_error("input '" + in + "' is empty (0 bytes)");
    if (access(in.c_str(), R_OK) != 0) runtime_error("cannot read input '" + in + "': " + std::strerror(errno));
}

// Fails early (before hours of pass 1) when OUT cannot be created.
void check_output(const std::string& in, const std::string& out, const std::string& temp) {
    if (media::output_format_for(out).empty())
        usage_error("cannot tell an H.264-capable container format from the output name '" + out +
                    "' (use an extension such as .mp4, .mov or .mkv)");
    struct stat so, si;
    if (stat(out.c_str(), &so) == 0) {
        if (S_ISDIR(so.st_mode)) usage_error("output '" + out + "' is a directory");
        if (stat(in.c_str(), &si) == 0 && so.st_dev == si.st_dev && so.st_ino == si.st_ino)
            usage_error("output '" + out + "' is the input file");
    }
    int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int err = errno;
        std::string dir = dir_name(out).empty() ? "." : dir_name(out);
        if (dir.size() > 1 && dir.back() == '/') dir.pop_back();
        struct stat sd;
        if (err == ENOENT && stat(dir.c_str(), &sd) != 0)
            runtime_error("cannot write output '" + out + "': directory '" + dir + "' does not exist");
        runtime_error("cannot write output '" + out + "': cannot create a file in '" + dir + "': " +
                      std::strerror(err));
    }
    close(fd);
    unlink(temp.c_str());
}

int run(int argc, char** argv) {
    Options o = parse_args(argc, argv);
    if (o.help) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (o.plugin.empty()) usage_error("no plugin given (-f PLUGIN.so); see aerohost -h");
    if (!o.list_params && o.input.empty()) usage_error("no input video given; see aerohost -h");

    media::set_log_level(o.quiet ? media::LogLevel::Quiet : media::LogLevel::Error);

    Plugin plugin(o.plugin);
    if (o.list_params) {
        list_params(plugin);
        return 0;
    }

    const bool do1 = o.pass != 2, do2 = o.pass != 1;
    std::string out, temp;
    if (do2) {
        out = o.output.empty() ? strip_extension(base_name(o.input)) + ".stab.mp4" : o.output;
        temp = dir_name(out) + "." + base_name(out) + ".tmp-" + std::to_string(getpid()) + extension(out);
    }
    std::string log = o.log;
    if (log.empty()) log = o.pass == 0 ? out + ".log" : o.input + ".aerostab.log";

    Instance inst(plugin);
    inst.set_param("log", log, false);
    for (const auto& p : o.params) inst.set_param(p.first, p.second, true);
    const bool want_objects = !o.tracks.empty() || o.draw_tracks;
    std::string detect_mode;
    if (want_objects) {
        if (!o.tracks.empty() && !plugin.has_get_objects())
            usage_error("--tracks: plugin '" + plugin.path() + "' does not report moving objects (no get_objects)");
        if (!plugin.has_param("detect"))
            usage_error("plugin '" + plugin.path() + "' has no moving-object detection (no parameter 'detect')");
        bool user_set = false;
        for (const auto& p : o.params) user_set = user_set || p.first == "detect";
        if (!user_set) inst.set_param("detect", "integrated", false);
        char buf[64] = "";
        inst.check(inst.api().get_param(inst.get(), "detect", buf, sizeof buf), "get_param(detect)");
        detect_mode = buf;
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

    check_input(o.input);
    if (!o.tracks.empty()) {  // fail now, not after the passes
        const std::string probe = o.tracks + ".tmp-" + std::to_string(getpid());
        FILE* f = std::fopen(probe.c_str(), "w");
        if (!f) runtime_error("cannot write tracks '" + o.tracks + "': " + std::strerror(errno));
        std::fclose(f);
        std::remove(probe.c_str());
    }
    if (do2) {
        check_output(o.input, out, temp);
        try {
            media::check_audio_copy(o.input, out);
        } catch (const media::Error& e) {
            runtime_error(e.what());
        }
    }
    if (!do1) {
        struct stat sb;
        if (stat(log.c_str(), &sb) != 0)
            runtime_error("log '" + log + "' does not exist (run --pass 1 first, or give --log)");
    }

    // Planar formats go through as they are (no conversion) when the plugin takes them.
    const std::vector<media::PixelFormat> planar = o.packed ? std::vector<media::PixelFormat>() : plugin.planar_formats();
    int64_t frames = -1;
    if (do1) {
        auto reader = open_input(o.input, planar);
        frames = run_pass1(o, inst, *reader).frames;
    }
    if (do2) {
        // libav*'s own decoder messages were shown by pass 1 already.
        if (do1) media::set_log_level(media::LogLevel::Quiet);
        auto reader = open_input(o.input, planar);  // a fresh decoder: the same frames from the start
        TempFile tmp(temp);
        frames = run_pass2(o, inst, *reader, tmp, out, frames, log).frames;
        tmp.commit(out);
    }
    if (!o.tracks.empty()) write_tracks(o, inst, frames);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    install_signal_handlers();
    try {
        return run(argc, argv);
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
