// aeroeval compare — stabilizers x clips: the paper's tables (ITF, detection
// integrated vs after stabilization), the modern measures, speed, and a
// per-frame PSNR plot (Fig. 12).
//
// The parts: compare/clips (what to run on), compare/system_* (one runner
// per system), compare/clip_run (run and measure one clip), compare/report
// and compare/psnr_plot (the tables and Fig. 12).
#include "args.hpp"
#include "commands.hpp"
#include "compare/clip_run.hpp"
#include "compare/clips.hpp"
#include "compare/report.hpp"
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"
#include "metrics_engine.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "video_io.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <sstream>

namespace aeroeval::cli {

const char* const kCompareUsage =
    "usage: aeroeval compare --out DIR [--clips DIR_OR_FILE[,...]] [CLIP...] [options]\n"
    "       aeroeval compare --out DIR --make-clips hover,pan,static-movers --image STILL [options]\n"
    "\n"
    "Runs every system on every clip, measures each output with `aeroeval metrics`'\n"
    "engine and prints, as Markdown (also DIR/tables.md) and CSV (DIR/*.csv):\n"
    "  Table 1    ITF of the original and of each system (luma; in brackets: over real picture)\n"
    "  Tables 2/3 detection per video, integrated (aerostab) vs after stabilization (after):\n"
    "             objects, detections, DR, FAR, MOTA, MOTP, IDF1\n"
    "  modern     real-picture share, Liu et al. cropping/zoom/distortion/stability, residual\n"
    "             shake, and each system's frames per second (wall time incl. decode/encode)\n"
    "  camera path  per clip: each system's residual shake, zoom (output scale / input scale,\n"
    "             mean s_t of B_t), real-picture share and output motion against the clip's\n"
    "             intended camera (with CLIP.path.csv; the large-mover figure: drift from the\n"
    "             first frame for a static camera, deviation from the intended path otherwise);\n"
    "             also DIR/path_tables.md and DIR/path_tables.csv\n"
    "and DIR/CLIP.psnr.png, the per-frame PSNR of the original and each system (Fig. 12,\n"
    "gnuplot). A system that cannot run is reported as missing, with the reason.\n"
    "\n"
    "clips: video files, or directories (every .mp4/.mkv/.mov/.avi in them). Sidecars of\n"
    "CLIP.mp4, used when present: CLIP.path.csv (synth true path: residual shake),\n"
    "CLIP.gt.txt (MOT ground truth of the movers: detection), CLIP.still.jpg|.png (the\n"
    "world still: residual shake in still mode; else --image, except for clips with a\n"
    "CLIP.structure.txt or CLIP.world.png: scenes with depth and large-mover scenes do not\n"
    "register to the still, their residual shake comes from CLIP.path.csv carried over by B_t).\n"
    "\n"
    "systems (--systems, comma-separated, default all):\n"
    "  original  the clip itself\n"
    "  aerostab  AEROHOST -f PLUGIN IN -o OUT -q --crf 18, plus --tracks FILE\n"
    "            -p detect=integrated when aerohost offers it: Table 2\n"
    "  vidstab   ffmpeg vidstabdetect=result=T.trf, then vidstabtransform=input=T.trf\n"
    "            (libvidstab defaults: smoothing 10, optzoom 1, crop keep), libx264 crf 18\n"
    "  deshake   ffmpeg -vf deshake (defaults), libx264 crf 18\n"
    "  opencv    aeroeval videostab IN OUT (TwoPassStabilizer, see its --help)\n"
    "  after     detection after stabilization (Table 3): by default AEROHOST ... --tracks\n"
    "            FILE -p detect=after when the plugin offers that mode; or --after-cmd\n"
    "            TEMPLATE, a shell command with {in} {out} {tracks} {aerohost} {plugin}\n"
    "            replaced, which must write the stabilized video {out} and the tracks\n"
    "            {tracks} (MOT results format; in the original's frame pixels, or with\n"
    "            --after-tracks-frame output in {out}'s, mapped back with B_t^-1)\n"
    "\n"
    "options:\n"
    "  --out DIR            output directory (required)\n"
    "  --clips LIST         clips or directories, comma-separated (positional CLIPs also count)\n"
    "  --make-clips SCENES  first render these synth scenes into DIR/clips (needs --image;\n"
    "                       hover, pan, handheld, static-movers, large-mover, large-mover-pan,\n"
    "                       forward, orbit, low-hover);\n"
    "                       with --frames (default 240), --size (640x480), --seed S (default 1;\n"
    "                       the i-th scene, from 0, gets seed S + i)\n"
    "  --image STILL        world still for clips without a CLIP.still.* sidecar\n"
    "  --systems LIST       default original,aerostab,vidstab,deshake,opencv,after\n"
    "  --variants 'NAME=PARAMS;NAME2=PARAMS2'  extra systems aerostab:NAME, each aerostab's\n"
    "                       command with PARAMS added (e.g. -p smoother=l1 -p zoom=1.05); in\n"
    "                       PARAMS, {vidstab_zoom} becomes the zoom of vidstab's output on that\n"
    "                       clip (mean s_t of its B_t, at least 1; needs vidstab in --systems). A\n"
    "                       variant whose aerohost run fails is reported missing with its message\n"
    "  --measures all|shake all (default); shake: only what the camera-path tables need (no\n"
    "                       frame-to-frame SIFT for the stability score, no detection scores,\n"
    "                       no Table 1-3 or Fig. 12): about half the measuring time\n"
    "  --aerohost PATH      default: ../host/aerohost next to this aeroeval\n"
    "  --plugin PATH        default: ../aerostab.so next to this aeroeval\n"
    "  --after-cmd TEMPLATE the after-stabilization detection baseline (see above)\n"
    "  --after-tracks-frame input|output  where its tracks' coordinates live (default input)\n"
    "  --iou T              detection IoU threshold (default 0.2)\n"
    "  --tracks-origin 1|0  origin of the systems' track boxes: 1 (default: MOTChallenge, as the\n"
    "                       GT and aerohost --tracks) or 0 (pixel i spans [i, i+1))\n"
    "  --sift-features N    SIFT keypoints per frame for the Liu measures (default 1000)\n"
    "  --threads N          worker threads of the measurements (default: all cores)\n"
    "  --quiet              no tables on stdout (files only), no progress line\n";

namespace {

struct Variant {
    std::string name, params;
};

bool validVariantName(const std::string& n) {
    if (n.empty()) return false;
    for (char c : n)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
    return true;
}

// --variants 'NAME=PARAMS;...'.
std::vector<Variant> parseVariants(const Args& a, const std::vector<std::string>& systems) {
    std::vector<Variant> vs;
    const auto spec = a.get("--variants");
    if (!spec) return vs;
    std::string item;
    std::istringstream in(*spec);
    while (std::getline(in, item, ';')) {
        if (item.find_first_not_of(" \t") == std::string::npos) continue;
        const size_t eq = item.find('=');
        Variant v{eq == std::string::npos ? "" : item.substr(0, eq), eq == std::string::npos ? "" : item.substr(eq + 1)};
        v.name.erase(0, v.name.find_first_not_of(" \t"));
        if (!validVariantName(v.name) || v.params.find_first_not_of(" \t") == std::string::npos)
            throw UsageError("--variants: expected NAME=PARAMS (NAME of letters, digits, _ - .), got '" + item + "'");
        for (const Variant& w : vs)
            if (w.name == v.name) throw UsageError("--variants: '" + v.name + "' given twice");
        if (v.params.find("{vidstab_zoom}") != std::string::npos &&
            std::find(systems.begin(), systems.end(), "vidstab") == systems.end())
            throw UsageError("--variants: '" + v.name + "' uses {vidstab_zoom}: add vidstab to --systems");
        vs.push_back(v);
    }
    return vs;
}

std::vector<std::string> parseSystems(const Args& a) {
    std::vector<std::string> systems = splitList(a.str("--systems", "original,aerostab,vidstab,deshake,opencv,after"));
    for (const std::string& s : systems)
        if (std::find(std::begin(kSystemNames), std::end(kSystemNames), s) == std::end(kSystemNames))
            throw UsageError("--systems: unknown system '" + s + "'");
    if (systems.empty()) throw UsageError("--systems: empty list");
    return systems;
}

// The runners of --systems, each asked once whether it can run here.
std::vector<System> makeSystems(const Args& a, const std::vector<std::string>& names, const std::vector<Variant>& variants,
                                const std::string& here) {
    RunnerSettings rs;
    rs.self = here + "/aeroeval";
    rs.aerohost = std::make_shared<AerohostProbe>(a.str("--aerohost", here + "/../host/aerohost"),
                                                  a.str("--plugin", here + "/../aerostab.so"));
    rs.after_cmd = a.get("--after-cmd");
    rs.after_tracks_in_output = a.str("--after-tracks-frame", "input") == "output";
    std::vector<System> systems;
    for (const std::string& n : names) {
        System s;
        s.runner = makeRunner(n, rs);
        s.unavailable = s.runner->unavailable();
        systems.push_back(std::move(s));
    }
    for (const Variant& v : variants) {
        System s;
        s.runner = makeVariantRunner(rs.aerohost, v.name, v.params);
        s.unavailable = s.runner->unavailable();
        systems.push_back(std::move(s));
    }
    return systems;
}

}  // namespace

int runCompare(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--out", "--clips", "--make-clips", "--image", "--systems", "--aerohost", "--plugin", "--after-cmd",
                  "--iou", "--sift-features", "--threads", "--frames", "--size", "--seed", "--after-tracks-frame",
                  "--tracks-origin", "--variants", "--measures"},
                 {"--quiet"});
    const auto out_dir = a.get("--out");
    if (!out_dir) throw UsageError("--out DIR is required");
    CompareRun run;
    run.out_dir = *out_dir;
    run.quiet = a.flag("--quiet");
    std::vector<std::string> names = parseSystems(a);
    const std::vector<Variant> variants = parseVariants(a, names);
    const std::string measures = a.str("--measures", "all");
    if (measures != "all" && measures != "shake") throw UsageError("--measures must be all or shake");
    run.metrics = parseMetricsOptions(a);
    run.metrics.stability = run.detection = measures == "all";
    run.metrics.progress = !run.quiet;
    if (!mkdirs(*out_dir)) throw InputError("cannot create output directory '" + *out_dir + "'");

    std::vector<std::string> clip_args = a.positional();
    if (auto c = a.get("--clips"))
        for (const std::string& s : splitList(*c)) clip_args.push_back(s);
    for (const std::string& v : makeClips(a, *out_dir, run.quiet)) clip_args.push_back(v);
    if (clip_args.empty()) throw UsageError("no clips: give --clips, CLIP arguments or --make-clips");
    const std::vector<Clip> clips = findClips(clip_args, a.str("--image", ""));

    const std::string tracks_origin = a.str("--tracks-origin", "1");
    if (tracks_origin != "0" && tracks_origin != "1") throw UsageError("--tracks-origin must be 0 or 1");
    run.tracks_zero_based = tracks_origin == "0";
    const std::string after_frame = a.str("--after-tracks-frame", "input");
    if (after_frame != "input" && after_frame != "output") throw UsageError("--after-tracks-frame must be input or output");
    run.systems = makeSystems(a, names, variants, selfDir());
    for (const System& s : run.systems)
        if (std::find(names.begin(), names.end(), s.runner->name()) == names.end()) names.push_back(s.runner->name());
    const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;

    std::vector<ClipOutcome> outcomes;
    for (size_t ci = 0; ci < clips.size(); ++ci) outcomes.push_back(runClip(clips[ci], ci, clips.size(), run));

    const std::string md =
        writeReport(ReportInput{*out_dir, clips, outcomes, names, run.metrics.iou, have_gnuplot, measures == "shake"});
    if (!run.quiet) {
        progressDone();
        std::fputs(md.c_str(), stdout);
    }
    return 0;
}

}  // namespace aeroeval::cli
