#include "compare/clip_run.hpp"

#include "compare/shell.hpp"
#include "progress.hpp"
#include "video_io.hpp"

#include "aerostab_common/paths.hpp"

namespace aeroeval::cli {
namespace {

// What the measurement of every output of a clip shares.
struct ClipInputs {
    std::optional<PathRecord> truth;
    std::optional<std::vector<MotRow>> gt;
    MetricsInputs in;  // still and truth; reference, gt and tracks are set per output
};

const StillRegistrar* stillFor(const Clip& clip, CompareRun& run) {
    if (clip.still.empty()) return nullptr;
    auto& s = run.stills[clip.still];
    if (!s) {
        StillRegOptions so;
        so.frame_max_side = run.metrics.shake_max_side;
        s.emplace(readStill(clip.still), so);
    }
    return &*s;
}

// The system's tracks in the GT's convention, or nothing (and why, in r).
std::optional<std::vector<MotRow>> readTracks(SystemResult& r, const Clip& clip, bool have_gt,
                                              bool zero_based) {
    std::optional<std::vector<MotRow>> tracks;
    if (r.tracks.empty()) return tracks;
    if (!isFile(r.tracks)) {
        r.detection_missing = "the system wrote no tracks file";
    } else if (!have_gt) {
        r.detection_missing = "no ground truth (" + aerostab_common::strip_extension(clip.video) + ".gt.txt)";
    } else {
        try {
            tracks = readMotFile(r.tracks, MotKind::Results);
            if (zero_based)
                for (MotRow& row : *tracks) row.box.x += 1.0, row.box.y += 1.0;
        } catch (const InputError& e) {
            r.detection_missing = e.what();
        }
    }
    return tracks;
}

// The metrics of a system's output (its detection figures when it wrote tracks).
void measureOutput(SystemResult& r, const SystemRunner& runner, const ClipInputs& ci, const Clip& clip,
                   const VideoMetrics& original, const std::string& tag, const CompareRun& run) {
    const std::optional<std::vector<MotRow>> tracks = readTracks(r, clip, bool(ci.gt), run.tracks_zero_based);
    MetricsInputs vin = ci.in;
    vin.reference = &original;
    vin.gt = tracks && ci.gt && run.detection ? &*ci.gt : nullptr;
    vin.tracks = tracks && run.detection ? &*tracks : nullptr;
    if (!run.quiet) progressStep(tag + ": measuring");
    MetricsOptions mo = run.metrics;
    mo.label = tag;
    mo.tracks_in_output = runner.tracksInOutput();
    try {
        r.metrics = analyseVideo(r.output, VideoRole::Output, vin, mo);
    } catch (const InputError& e) {
        r.missing = std::string("output not measurable: ") + e.what();
        r.ran = false;
    }
}

}  // namespace

ClipOutcome runClip(const Clip& clip, size_t index, size_t count, CompareRun& run) {
    const std::string cdir = run.out_dir + "/" + clip.name;
    if (!mkdirs(cdir)) throw InputError("cannot create '" + cdir + "'");
    const std::string tag =
        "[compare clip " + std::to_string(index + 1) + "/" + std::to_string(count) + " " + clip.name + "]";
    ClipInputs ci;
    if (!clip.truth.empty()) ci.truth = readPathFile(clip.truth);
    if (!clip.gt.empty()) ci.gt = readMotFile(clip.gt, MotKind::GroundTruth);
    ci.in.still = stillFor(clip, run);
    ci.in.truth = ci.truth ? &*ci.truth : nullptr;
    if (!run.quiet) progressStep(tag + " original: measuring");
    MetricsOptions mo = run.metrics;
    mo.label = tag + " original";
    ClipOutcome out;
    VideoMetrics original = analyseVideo(clip.video, VideoRole::Reference, ci.in, mo);

    const int nsys = int(run.systems.size());
    for (int si = 0; si < nsys; ++si) {
        const System& sys = run.systems[si];
        const std::string stag =
            tag + " " + sys.runner->name() + " (" + std::to_string(si + 1) + "/" + std::to_string(nsys) + ")";
        SystemResult r;
        if (!sys.unavailable.empty()) {
            r.system = sys.runner->name();
            r.missing = sys.unavailable;
        } else {
            r = sys.runner->run(ClipJob{clip, cdir, stag, original, run.quiet, &out.results});
            if (r.ran && !r.metrics) measureOutput(r, *sys.runner, ci, clip, original, stag, run);
        }
        out.results.push_back(std::move(r));
    }
    original.features.clear();
    original.features.shrink_to_fit();
    out.original = std::move(original);
    return out;
}

}  // namespace aeroeval::cli
