#include "compare/system_runner.hpp"

#include "compare/shell.hpp"
#include "progress.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace aeroeval::cli {

const char* const kSystemNames[6] = {"original", "aerostab", "vidstab", "deshake", "opencv", "after"};

const char* const FfmpegFilterRunner::kX264 = " -c:v libx264 -crf 18 -preset medium -pix_fmt yuv420p ";

SystemResult CommandRunner::run(const ClipJob& job) const {
    SystemResult r;
    r.system = name();
    r.output = job.dir + "/" + stem() + ".mp4";
    const std::string log = job.dir + "/" + stem() + ".log";
    std::remove(r.output.c_str());
    const Command c = commandFor(job, quote(job.clip.video), quote(r.output));
    if (!c.cannot.empty()) {
        r.missing = c.cannot;
        return r;
    }
    r.tracks = c.tracks;
    r.detection_missing = c.detection_missing;
    if (!job.quiet) progressStep(job.tag + ": running");
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = runLogged(c.shell, log);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc != 0 || !isFile(r.output)) {
        r.missing = "failed (exit " + std::to_string(rc) + "): " + logTail(log) + " [log: " + log + "]";
        return r;
    }
    r.ran = true;
    r.fps = job.original.frames / std::max(r.seconds, 1e-9);
    return r;
}

AerohostProbe::AerohostProbe(const std::string& aerohost_path, const std::string& plugin_path)
    : aerohost(aerohost_path), plugin(plugin_path) {
    if (!isFile(aerohost)) missing = "aerohost not found at " + aerohost + " (use --aerohost)";
    else if (!isFile(plugin)) missing = "plugin not found at " + plugin + " (use --plugin)";
    tracks = missing.empty() && commandOutputHas(quote(aerohost) + " --help", "--tracks");
    after = tracks && commandOutputHas(quote(aerohost) + " -f " + quote(plugin) + " --list-params", "integrated|after");
}

FfmpegFilterRunner::FfmpegFilterRunner(const std::string& filter, const std::string& no_filter) {
    if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) missing_ = "ffmpeg not installed";
    else if (!commandOutputHas("ffmpeg -hide_banner -filters", filter)) missing_ = no_filter;
}

std::unique_ptr<SystemRunner> makeRunner(const std::string& name, const RunnerSettings& s) {
    if (name == "original") return makeOriginalRunner();
    if (name == "aerostab") return makeAerostabRunner(s.aerohost);
    if (name == "vidstab") return makeVidstabRunner();
    if (name == "deshake") return makeDeshakeRunner();
    if (name == "opencv") return makeOpencvRunner(s.self);
    if (name == "after") return makeAfterRunner(s.aerohost, s.after_cmd, s.after_tracks_in_output);
    return nullptr;
}

}  // namespace aeroeval::cli
