// system_runner.hpp — one stabilizer that `aeroeval compare` runs on a clip.
// Each system (original, aerostab, vidstab, deshake, opencv, after) is a
// SystemRunner in a file of its own (system_NAME.cpp); compare runs them in
// turn and measures what they wrote with the metrics engine.
#pragma once

#include "compare/clips.hpp"
#include "metrics_engine.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aeroeval::cli {

// What a system did on one clip, and (once measured) the figures of its output.
struct SystemResult {
    std::string system;
    bool ran = false;
    std::string missing;  // why not (when !ran, or metrics failed)
    std::string output, tracks;
    double seconds = 0, fps = 0;
    std::optional<VideoMetrics> metrics;
    std::string detection_missing;  // why no detection figures
};

// One clip as a runner sees it.
struct ClipJob {
    const Clip& clip;
    std::string dir;               // DIR/CLIP: outputs and logs go here
    std::string tag;               // the progress line's prefix for this system
    const VideoMetrics& original;  // the clip's own figures (features dropped by the original runner)
    bool quiet = false;
    const std::vector<SystemResult>* earlier = nullptr;  // the systems run on this clip before this one
};

class SystemRunner {
public:
    virtual ~SystemRunner() = default;
    virtual std::string name() const = 0;
    // Why it cannot run on this machine; "" when it can. Asked once, before the clips.
    virtual std::string unavailable() const { return {}; }
    // The name of its files in DIR/CLIP/ (outputs, logs).
    virtual std::string stem() const { return name(); }
    // Its tracks are in its output's frame pixels (mapped back with B_t^-1).
    virtual bool tracksInOutput() const { return false; }
    // Runs on a clip. A result that ran without metrics is measured by the caller.
    virtual SystemResult run(const ClipJob& job) const = 0;
};

// A system run as one shell command from IN to DIR/STEM.mp4, timed; its log
// is DIR/STEM.log.
class CommandRunner : public SystemRunner {
public:
    SystemResult run(const ClipJob& job) const final;
    struct Command {
        std::string shell;              // the command line
        std::string tracks;             // the tracks file it writes, or ""
        std::string detection_missing;  // why there will be no detection figures
        std::string cannot;             // why it cannot run on this clip (then nothing is run)
    };

protected:
    // `in` and `out` are quoted for the shell already; `dir` is not.
    virtual Command command(const std::string& in, const std::string& out, const std::string& dir) const = 0;
    // The same knowing the clip (the systems run on it before); by default command().
    virtual Command commandFor(const ClipJob& job, const std::string& in, const std::string& out) const {
        return command(in, out, job.dir);
    }
};

// What aerohost offers, probed once for the aerostab and after systems.
struct AerohostProbe {
    std::string aerohost, plugin;
    std::string missing;  // why aerohost cannot run, or ""
    bool tracks = false;  // --tracks (integrated detection)
    bool after = false;   // also -p detect=after
    AerohostProbe(const std::string& aerohost, const std::string& plugin);
};

// The names --systems accepts, in the default order.
extern const char* const kSystemNames[6];

struct RunnerSettings {
    std::string self;  // this aeroeval (for the opencv system)
    std::shared_ptr<const AerohostProbe> aerohost;
    std::optional<std::string> after_cmd;
    bool after_tracks_in_output = false;
};

std::unique_ptr<SystemRunner> makeOriginalRunner();
std::unique_ptr<SystemRunner> makeAerostabRunner(std::shared_ptr<const AerohostProbe> aerohost);
std::unique_ptr<SystemRunner> makeVidstabRunner();
std::unique_ptr<SystemRunner> makeDeshakeRunner();
std::unique_ptr<SystemRunner> makeOpencvRunner(const std::string& aeroeval);
// "aerostab:NAME": aerostab with `params` added ("-p a=b -p c=d"; {vidstab_zoom}
// is replaced by the zoom of vidstab's output on the clip, mean s_t of its B_t).
std::unique_ptr<SystemRunner> makeVariantRunner(std::shared_ptr<const AerohostProbe> aerohost, const std::string& name,
                                                const std::string& params);
// The aerohost command both aerostab and its variants run (integrated detection when offered).
CommandRunner::Command aerohostCommand(const AerohostProbe& probe, const std::string& in, const std::string& out,
                                       const std::string& dir, const std::string& stem);
std::unique_ptr<SystemRunner> makeAfterRunner(std::shared_ptr<const AerohostProbe> aerohost,
                                              std::optional<std::string> after_cmd, bool tracks_in_output);
// The runner of a name from kSystemNames.
std::unique_ptr<SystemRunner> makeRunner(const std::string& name, const RunnerSettings& s);

// A system that is an ffmpeg filter: unavailable without ffmpeg or without
// that filter in it.
class FfmpegFilterRunner : public CommandRunner {
public:
    // `no_filter`: the reason given when this ffmpeg lacks `filter`.
    FfmpegFilterRunner(const std::string& filter, const std::string& no_filter);
    std::string unavailable() const override { return missing_; }

protected:
    // The libx264 options of the output.
    static const char* const kX264;

private:
    std::string missing_;
};

}  // namespace aeroeval::cli
