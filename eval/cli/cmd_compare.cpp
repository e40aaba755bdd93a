// aeroeval compare — stabilizers x clips: the paper's tables (ITF, detection
// integrated vs after stabilization), the modern measures, speed, and a
// per-frame PSNR plot (Fig. 12).
#include "args.hpp"
#include "commands.hpp"
#include "metrics_engine.hpp"
#include "parallel.hpp"
#include "progress.hpp"
#include "video_io.hpp"

#include "aeroeval/world3d.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <fstream>
#include <limits.h>
#include <map>
#include <optional>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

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
    "  modern     real-picture share, Liu et al. cropping/distortion/stability, residual\n"
    "             shake, and each system's frames per second (wall time incl. decode/encode)\n"
    "and DIR/CLIP.psnr.png, the per-frame PSNR of the original and each system (Fig. 12,\n"
    "gnuplot). A system that cannot run is reported as missing, with the reason.\n"
    "\n"
    "clips: video files, or directories (every .mp4/.mkv/.mov/.avi in them). Sidecars of\n"
    "CLIP.mp4, used when present: CLIP.path.csv (synth true path: residual shake),\n"
    "CLIP.gt.txt (MOT ground truth of the movers: detection), CLIP.still.jpg|.png (the\n"
    "world still: residual shake in still mode; else --image, except for clips with a\n"
    "CLIP.structure.txt: scenes with depth do not register to the still, their residual\n"
    "shake comes from CLIP.path.csv, the ground-plane path).\n"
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
    "                       hover, pan, handheld, static-movers, forward, orbit, low-hover);\n"
    "                       with --frames (default 240), --size (640x480), --seed S (default 1;\n"
    "                       the i-th scene, from 0, gets seed S + i)\n"
    "  --image STILL        world still for clips without a CLIP.still.* sidecar\n"
    "  --systems LIST       default original,aerostab,vidstab,deshake,opencv,after\n"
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

const char* const kAllSystems[] = {"original", "aerostab", "vidstab", "deshake", "opencv", "after"};

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    std::stringstream ss(s);
    while (std::getline(ss, cur, ','))
        if (!cur.empty()) out.push_back(cur);
    return out;
}

bool isDir(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool isFile(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string stripExt(const std::string& p) {
    const size_t slash = p.find_last_of('/'), dot = p.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return p;
    return p.substr(0, dot);
}
std::string baseName(const std::string& p) {
    const size_t slash = p.find_last_of('/');
    return slash == std::string::npos ? p : p.substr(slash + 1);
}
std::string dirName(const std::string& p) {
    const size_t slash = p.find_last_of('/');
    return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string selfDir() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    return dirName(buf);
}

bool mkdirs(const std::string& p) {
    if (p.empty() || isDir(p)) return true;
    if (!mkdirs(dirName(p)) && dirName(p) != p) return false;
    return ::mkdir(p.c_str(), 0777) == 0 || isDir(p);
}

std::string tail(const std::string& path, size_t max_chars = 300) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    std::string t = s.str();
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
    if (t.size() > max_chars) t = "..." + t.substr(t.size() - max_chars);
    for (char& c : t)
        if (c == '\n' || c == '\r' || c == '|') c = ' ';
    return t;
}

// Runs a shell command, its output to `log`; returns the exit status (-1 if killed).
int runLogged(const std::string& cmd, const std::string& log) {
    const std::string full = "( " + cmd + " ) </dev/null >" + quote(log) + " 2>&1";
    const int st = std::system(full.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool commandOutputHas(const std::string& cmd, const std::string& needle) {
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return false;
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
    return out.find(needle) != std::string::npos;
}

struct Clip {
    std::string name, video, truth, gt, still;
};

struct SystemResult {
    std::string system;
    bool ran = false;
    std::string missing;  // why not (when !ran, or metrics failed)
    std::string output, tracks;
    double seconds = 0, fps = 0;
    std::optional<VideoMetrics> metrics;
    std::string detection_missing;  // why no detection figures
};

std::string f2(double v, int d = 2) {
    if (!std::isfinite(v)) return "n/a";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", d, v);
    return b;
}

// n empty Markdown table cells.
std::string emptyCells(int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "  |";
    return s;
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
    for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
}

}  // namespace

int runCompare(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--out", "--clips", "--make-clips", "--image", "--systems", "--aerohost", "--plugin", "--after-cmd",
                  "--iou", "--sift-features", "--threads", "--frames", "--size", "--seed", "--after-tracks-frame",
                  "--tracks-origin"},
                 {"--quiet"});
    const auto out_dir = a.get("--out");
    if (!out_dir) throw UsageError("--out DIR is required");
    const bool quiet = a.flag("--quiet");
    std::vector<std::string> systems = splitList(a.str("--systems", "original,aerostab,vidstab,deshake,opencv,after"));
    for (const std::string& s : systems)
        if (std::find(std::begin(kAllSystems), std::end(kAllSystems), s) == std::end(kAllSystems))
            throw UsageError("--systems: unknown system '" + s + "'");
    if (systems.empty()) throw UsageError("--systems: empty list");
    MetricsOptions mo;
    mo.threads = a.integer("--threads", defaultThreads());
    if (mo.threads < 1 || mo.threads > 256) throw UsageError("--threads must be 1..256");
    mo.iou = a.num("--iou", 0.2);
    if (!(mo.iou > 0 && mo.iou <= 1)) throw UsageError("--iou must be in (0, 1]");
    mo.sift.max_features = a.integer("--sift-features", 1000);
    mo.progress = !quiet;
    const std::string here = selfDir();
    const std::string aerohost = a.str("--aerohost", here + "/../host/aerohost");
    const std::string plugin = a.str("--plugin", here + "/../aerostab.so");
    const std::string self = here + "/aeroeval";
    if (!mkdirs(*out_dir)) throw InputError("cannot create output directory '" + *out_dir + "'");

    // Clips.
    std::vector<std::string> clip_args = a.positional();
    if (auto c = a.get("--clips"))
        for (const std::string& s : splitList(*c)) clip_args.push_back(s);
    if (auto scenes = a.get("--make-clips")) {
        const auto image = a.get("--image");
        if (!image) throw UsageError("--make-clips needs --image STILL");
        const std::string cdir = *out_dir + "/clips";
        if (!mkdirs(cdir)) throw InputError("cannot create '" + cdir + "'");
        const long seed0 = parseLong(a.str("--seed", "1"), "--seed");
        if (seed0 < 0) throw UsageError("--seed must be >= 0");
        int scene_index = 0;
        for (const std::string& sc : splitList(*scenes)) {
            const std::string base = cdir + "/" + sc;
            // Scene i gets seed + i: different shake and movers per clip.
            const std::string seed = std::to_string(seed0 + scene_index++);
            if (!quiet) progressStep("[compare] making clip " + sc + " (aeroeval synth --scene " + sc + ")");
            std::vector<std::string> sa = {"--image", *image, "-o", base + ".mp4", "--path-out", base + ".path.csv",
                                           "--gt-out", base + ".gt.txt", "--parked-out", base + ".parked.txt",
                                           "--scene", sc, "--frames", a.str("--frames", "240"), "--size",
                                           a.str("--size", "640x480"), "--seed", seed, "--quiet"};
            if (isScene3DName(sc)) sa.insert(sa.end(), {"--structure-out", base + ".structure.txt"});
            const int rc = runSynth(sa);
            if (rc != 0) throw InputError("synth of scene '" + sc + "' failed");
            clip_args.push_back(base + ".mp4");
        }
    }
    if (clip_args.empty()) throw UsageError("no clips: give --clips, CLIP arguments or --make-clips");
    std::vector<Clip> clips;
    auto addClip = [&](const std::string& v) {
        Clip c;
        c.video = v;
        c.name = stripExt(baseName(v));
        const std::string b = stripExt(v);
        if (isFile(b + ".path.csv")) c.truth = b + ".path.csv";
        if (isFile(b + ".gt.txt")) c.gt = b + ".gt.txt";
        for (const char* ext : {".still.jpg", ".still.png", ".still.jpeg"})
            if (c.still.empty() && isFile(b + ext)) c.still = b + ext;
        // A clip with depth (a .structure.txt sidecar: synth's forward, orbit,
        // low-hover) does not register to the still: its residual shake comes
        // from the ground-plane path instead.
        if (c.still.empty() && !isFile(b + ".structure.txt")) c.still = a.str("--image", "");
        clips.push_back(c);
    };
    for (const std::string& p : clip_args) {
        if (isDir(p)) {
            std::vector<std::string> files;
            if (DIR* d = ::opendir(p.c_str())) {
                while (dirent* e = ::readdir(d)) {
                    const std::string n = e->d_name;
                    const std::string ext = n.size() > 4 ? n.substr(n.size() - 4) : "";
                    // Hidden names are temporaries (aerostab_common::PendingFile), ".part." synth3d's.
                    if ((ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".avi") && n[0] != '.' &&
                        n.find(".part.") == std::string::npos && isFile(p + "/" + n))
                        files.push_back(p + "/" + n);
                }
                ::closedir(d);
            }
            std::sort(files.begin(), files.end());
            if (files.empty()) throw InputError("no video files in directory '" + p + "'");
            for (const auto& f : files) addClip(f);
        } else if (isFile(p)) {
            addClip(p);
        } else {
            throw InputError("clip '" + p + "' does not exist");
        }
    }

    // What can run here.
    std::map<std::string, std::string> unavailable;
    const bool have_ffmpeg = std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
    if (!isFile(aerohost)) unavailable["aerostab"] = "aerohost not found at " + aerohost + " (use --aerohost)";
    else if (!isFile(plugin)) unavailable["aerostab"] = "plugin not found at " + plugin + " (use --plugin)";
    if (!have_ffmpeg) {
        unavailable["vidstab"] = unavailable["deshake"] = "ffmpeg not installed";
    } else {
        if (!commandOutputHas("ffmpeg -hide_banner -filters", "vidstabdetect"))
            unavailable["vidstab"] = "this ffmpeg has no vidstabdetect filter (built without libvidstab)";
        if (!commandOutputHas("ffmpeg -hide_banner -filters", "deshake"))
            unavailable["deshake"] = "this ffmpeg has no deshake filter";
    }
    const bool aerohost_tracks = !unavailable.count("aerostab") && commandOutputHas(quote(aerohost) + " --help", "--tracks");
    const std::string tracks_origin = a.str("--tracks-origin", "1");
    if (tracks_origin != "0" && tracks_origin != "1") throw UsageError("--tracks-origin must be 0 or 1");
    const auto after_cmd = a.get("--after-cmd");
    const std::string after_frame = a.str("--after-tracks-frame", "input");
    if (after_frame != "input" && after_frame != "output") throw UsageError("--after-tracks-frame must be input or output");
    const bool aerohost_after =
        aerohost_tracks &&
        commandOutputHas(quote(aerohost) + " -f " + quote(plugin) + " --list-params", "integrated|after");
    if (!after_cmd && !aerohost_after)
        unavailable["after"] = unavailable.count("aerostab")
                                   ? unavailable["aerostab"]
                                   : "no after-stabilization detection baseline (aerohost/plugin offer no "
                                     "--tracks with -p detect=after; give --after-cmd TEMPLATE)";
    const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;

    std::map<std::string, std::optional<StillRegistrar>> stills;
    std::vector<std::vector<SystemResult>> results(clips.size());
    std::vector<VideoMetrics> refs(clips.size());
    const int nsys = int(systems.size());
    for (size_t ci = 0; ci < clips.size(); ++ci) {
        const Clip& clip = clips[ci];
        const std::string cdir = *out_dir + "/" + clip.name;
        if (!mkdirs(cdir)) throw InputError("cannot create '" + cdir + "'");
        const std::string tag = "[compare clip " + std::to_string(ci + 1) + "/" + std::to_string(clips.size()) + " " +
                                clip.name + "]";
        std::optional<PathRecord> truth;
        if (!clip.truth.empty()) truth = readPathFile(clip.truth);
        std::optional<std::vector<MotRow>> gt;
        if (!clip.gt.empty()) gt = readMotFile(clip.gt, MotKind::GroundTruth);
        const StillRegistrar* still = nullptr;
        if (!clip.still.empty()) {
            auto& s = stills[clip.still];
            if (!s) {
                StillRegOptions so;
                so.frame_max_side = mo.shake_max_side;
                s.emplace(readStill(clip.still), so);
            }
            still = &*s;
        }
        MetricsInputs rin;
        rin.still = still;
        rin.truth = truth ? &*truth : nullptr;
        if (!quiet) progressStep(tag + " original: measuring");
        mo.label = tag + " original";
        VideoMetrics ref = analyseVideo(clip.video, VideoRole::Reference, rin, mo);

        for (int si = 0; si < nsys; ++si) {
            const std::string& sys = systems[si];
            SystemResult r;
            r.system = sys;
            const std::string stag = tag + " " + sys + " (" + std::to_string(si + 1) + "/" + std::to_string(nsys) + ")";
            if (sys == "original") {
                r.ran = true;
                r.output = clip.video;
                r.metrics = ref;
                r.metrics->features.clear();
                r.detection_missing = "the original has no detections";
                results[ci].push_back(std::move(r));
                continue;
            }
            if (unavailable.count(sys)) {
                r.missing = unavailable[sys];
                results[ci].push_back(std::move(r));
                continue;
            }
            r.output = cdir + "/" + sys + ".mp4";
            const std::string log = cdir + "/" + sys + ".log";
            std::remove(r.output.c_str());
            std::string cmd;
            const std::string in = quote(clip.video), outq = quote(r.output);
            const std::string x264 = " -c:v libx264 -crf 18 -preset medium -pix_fmt yuv420p ";
            if (sys == "aerostab") {
                cmd = quote(aerohost) + " -f " + quote(plugin) + " " + in + " -o " + outq + " -q --crf 18";
                if (aerohost_tracks) {
                    r.tracks = cdir + "/" + sys + ".tracks.txt";
                    cmd += " --tracks " + quote(r.tracks) + " -p detect=integrated";
                } else {
                    r.detection_missing = "aerohost has no --tracks option yet (integrated detection not built)";
                }
            } else if (sys == "vidstab") {
                const std::string trf = quote(cdir + "/vidstab.trf");
                cmd = "ffmpeg -nostdin -y -v error -i " + in + " -vf vidstabdetect=result=" + trf + " -f null - && " +
                      "ffmpeg -nostdin -y -v error -i " + in + " -vf vidstabtransform=input=" + trf + x264 + outq;
                r.detection_missing = "vid.stab does no detection";
            } else if (sys == "deshake") {
                cmd = "ffmpeg -nostdin -y -v error -i " + in + " -vf deshake" + x264 + outq;
                r.detection_missing = "deshake does no detection";
            } else if (sys == "opencv") {
                cmd = quote(self) + " videostab " + in + " " + outq + " --quiet";
                r.detection_missing = "OpenCV videostab does no detection";
            } else if (sys == "after") {
                r.tracks = cdir + "/" + sys + ".tracks.txt";
                cmd = after_cmd ? *after_cmd
                                : "{aerohost} -f {plugin} {in} -o {out} -q --crf 18 --tracks {tracks} -p detect=after";
                replaceAll(cmd, "{in}", in);
                replaceAll(cmd, "{out}", outq);
                replaceAll(cmd, "{tracks}", quote(r.tracks));
                replaceAll(cmd, "{aerohost}", quote(aerohost));
                replaceAll(cmd, "{plugin}", quote(plugin));
            }
            if (!quiet) progressStep(stag + ": running");
            const auto t0 = std::chrono::steady_clock::now();
            const int rc = runLogged(cmd, log);
            r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (rc != 0 || !isFile(r.output)) {
                r.missing = "failed (exit " + std::to_string(rc) + "): " + tail(log) + " [log: " + log + "]";
                results[ci].push_back(std::move(r));
                continue;
            }
            r.ran = true;
            r.fps = ref.frames / std::max(r.seconds, 1e-9);
            std::optional<std::vector<MotRow>> tracks;
            if (!r.tracks.empty()) {
                if (!isFile(r.tracks)) {
                    r.detection_missing = "the system wrote no tracks file";
                } else if (!gt) {
                    r.detection_missing = "no ground truth (" + stripExt(clip.video) + ".gt.txt)";
                } else {
                    try {
                        tracks = readMotFile(r.tracks, MotKind::Results);
                        if (tracks_origin == "0")
                            for (MotRow& row : *tracks) row.box.x += 1.0, row.box.y += 1.0;
                    } catch (const InputError& e) {
                        r.detection_missing = e.what();
                    }
                }
            }
            MetricsInputs vin = rin;
            vin.reference = &ref;
            vin.gt = tracks && gt ? &*gt : nullptr;
            vin.tracks = tracks ? &*tracks : nullptr;
            if (!quiet) progressStep(stag + ": measuring");
            mo.label = stag;
            mo.tracks_in_output = sys == "after" && after_frame == "output";
            try {
                r.metrics = analyseVideo(r.output, VideoRole::Output, vin, mo);
            } catch (const InputError& e) {
                r.missing = std::string("output not measurable: ") + e.what();
                r.ran = false;
            }
            results[ci].push_back(std::move(r));
        }
        ref.features.clear();
        ref.features.shrink_to_fit();
        refs[ci] = std::move(ref);
    }

    // ---- Tables.
    std::ostringstream md;
    std::vector<std::pair<std::string, std::string>> notes;  // (clip/system, reason)
    auto note = [&](const std::string& who, const std::string& why) {
        for (const auto& n : notes)
            if (n.first == who && n.second == why) return;
        notes.emplace_back(who, why);
    };
    md << "### Table 1 - ITF (dB, luma; in brackets: over pixels that are real picture in both frames)\n\n| clip |";
    for (const auto& s : systems) md << " " << s << " |";
    md << "\n|---|";
    for (size_t i = 0; i < systems.size(); ++i) md << "---|";
    md << "\n";
    std::ofstream t1(*out_dir + "/table1_itf.csv");
    t1 << "clip,system,itf_db,itf_picture_db,itf_gain_db,status\n";
    for (size_t ci = 0; ci < clips.size(); ++ci) {
        md << "| " << clips[ci].name << " |";
        const VideoMetrics& ref = refs[ci];
        for (const SystemResult& r : results[ci]) {
            if (r.ran && r.metrics) {
                md << " " << f2(r.metrics->itf) << " [" << f2(r.metrics->itf_picture) << "] |";
            } else {
                md << " missing |";
                note(clips[ci].name + " / " + r.system, r.missing);
            }
            t1 << clips[ci].name << "," << r.system << ",";
            if (r.ran && r.metrics)
                t1 << f2(r.metrics->itf, 4) << "," << f2(r.metrics->itf_picture, 4) << ","
                   << f2(r.metrics->itf - ref.itf, 4) << ",ok\n";
            else
                t1 << ",,,\"missing: " << r.missing << "\"\n";
        }
        md << "\n";
    }

    auto detTable = [&](const std::string& title, const std::string& sys) {
        md << "\n### " << title << "\n\n| clip | objects | GT boxes | detections | TP | FP | FN | DR | FAR | FP/frame | "
              "MOTA | MOTP | IDF1 | ID sw. |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (size_t ci = 0; ci < clips.size(); ++ci) {
            const SystemResult* r = nullptr;
            for (const auto& x : results[ci])
                if (x.system == sys) r = &x;
            md << "| " << clips[ci].name << " |";
            if (!r) {
                md << " not run (not in --systems) |" << emptyCells(12) << "\n";
                continue;
            }
            if (r->ran && r->metrics && r->metrics->have_detection) {
                const DetectionSummary& d = r->metrics->detection;
                md << " " << d.gt_objects << " | " << d.gt_boxes << " | " << d.detections << " | " << d.tp << " | "
                   << d.fp << " | " << d.fn << " | " << f2(d.dr, 3) << " | " << f2(d.far, 3) << " | "
                   << f2(d.fp_per_frame, 2) << " | " << f2(d.mota, 3) << " | " << f2(d.motp, 3) << " | "
                   << f2(d.idf1, 3) << " | " << d.switches << " |\n";
            } else {
                const std::string why = !r->ran ? r->missing : r->detection_missing;
                md << " missing |" << emptyCells(12) << "\n";
                if (r->ran) note(clips[ci].name + " / " + sys + " (detection)", why);
                else note(clips[ci].name + " / " + sys, why);
            }
        }
    };
    detTable("Table 2 - detection, integrated with stabilization (aerostab), IoU >= " + f2(mo.iou, 2), "aerostab");
    detTable("Table 3 - detection after stabilization (after), IoU >= " + f2(mo.iou, 2), "after");
    {
        std::ofstream t23(*out_dir + "/tables23_detection.csv");
        t23 << "clip,system,iou,gt_objects,gt_boxes,detections,ignored,tp,fp,fn,dr,far,fp_per_frame,mota,motp_iou,idf1,"
               "idp,idr,id_switches,status\n";
        for (size_t ci = 0; ci < clips.size(); ++ci)
            for (const SystemResult& r : results[ci]) {
                if (r.system != "aerostab" && r.system != "after") continue;
                t23 << clips[ci].name << "," << r.system << "," << mo.iou << ",";
                if (r.ran && r.metrics && r.metrics->have_detection) {
                    const DetectionSummary& d = r.metrics->detection;
                    t23 << d.gt_objects << "," << d.gt_boxes << "," << d.detections << "," << d.ignored << "," << d.tp
                        << "," << d.fp << "," << d.fn << "," << f2(d.dr, 5) << "," << f2(d.far, 5) << ","
                        << f2(d.fp_per_frame, 4) << "," << f2(d.mota, 5) << "," << f2(d.motp, 5) << ","
                        << f2(d.idf1, 5) << "," << f2(d.idp, 5) << "," << f2(d.idr, 5) << "," << d.switches << ",ok\n";
                } else {
                    t23 << ",,,,,,,,,,,,,,,,\"missing: " << (!r.ran ? r.missing : r.detection_missing) << "\"\n";
                }
            }
    }

    md << "\n### Modern measures and speed\n\nreal picture = share of each frame that shows its own input frame "
          "(mean / min); CR = cropping ratio (mean, min), DV = distortion sigma2/sigma1 (worst frame); stability = "
          "(translation + rotation)/2 [x / y]; residual shake = RMS px of the view about its own 1 s low-pass "
          "(registered to the still; [x / y]); fps = frames / wall time of the run (decode + stabilize + x264 "
          "encode, 2 cores shared).\n\n"
          "| clip | system | ITF real-pic. | real picture | CR | DV | stability [x / y] | residual shake px [x / y] | fps |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    std::ofstream mc(*out_dir + "/modern.csv");
    mc << "clip,system,frames,itf_db,itf_picture_db,picture_share_mean,picture_share_min,cropping_ratio,cropping_min,"
          "distortion_worst,distortion_mean,stability,stability_translation,stability_rotation,stability_x,stability_y,"
          "shake_mode,shake_px,shake_x_px,shake_y_px,shake_corner_rms_px,seconds,fps,status\n";
    for (size_t ci = 0; ci < clips.size(); ++ci)
        for (const SystemResult& r : results[ci]) {
            md << "| " << clips[ci].name << " | " << r.system << " |";
            mc << clips[ci].name << "," << r.system << ",";
            if (!(r.ran && r.metrics)) {
                md << " missing |" << emptyCells(6) << "\n";
                mc << ",,,,,,,,,,,,,,,,,,,,,\"missing: " << r.missing << "\"\n";
                note(clips[ci].name + " / " + r.system, r.missing);
                continue;
            }
            const VideoMetrics& m = *r.metrics;
            const bool orig = r.system == "original";
            md << " " << f2(m.itf_picture) << " | " << f2(100 * m.share_mean, 1) << "% / " << f2(100 * m.share_min, 1)
               << "% | " << (m.have_crop ? f2(m.crop.cropping, 3) + " (" + f2(m.crop.cropping_min, 3) + ")" : "-")
               << " | " << (m.have_crop ? f2(m.crop.distortion, 4) : "-") << " | " << f2(m.stability.score, 3) << " ["
               << f2(m.stability.x, 2) << " / " << f2(m.stability.y, 2) << "] | "
               << (m.have_shake ? f2(m.shake.rms, 3) + " [" + f2(m.shake.rms_x, 2) + " / " + f2(m.shake.rms_y, 2) + "]" +
                                      (m.shake_mode == "still" ? "" : " (" + m.shake_mode + ")")
                                : "-")
               << " | " << (orig ? "-" : f2(r.fps, 1)) << " |\n";
            mc << m.frames << "," << f2(m.itf, 4) << "," << f2(m.itf_picture, 4) << "," << f2(m.share_mean, 5) << ","
               << f2(m.share_min, 5) << ",";
            if (m.have_crop)
                mc << f2(m.crop.cropping, 5) << "," << f2(m.crop.cropping_min, 5) << "," << f2(m.crop.distortion, 5)
                   << "," << f2(m.crop.distortion_mean, 5) << ",";
            else
                mc << ",,,,";
            mc << f2(m.stability.score, 5) << "," << f2(m.stability.translation, 5) << "," << f2(m.stability.rotation, 5)
               << "," << f2(m.stability.x, 5) << "," << f2(m.stability.y, 5) << ",";
            if (m.have_shake)
                mc << m.shake_mode << "," << f2(m.shake.rms, 4) << "," << f2(m.shake.rms_x, 4) << ","
                   << f2(m.shake.rms_y, 4) << "," << f2(m.shake.corner_rms, 4) << ",";
            else
                mc << ",,,,,";
            mc << (orig ? "" : f2(r.seconds, 3)) << "," << (orig ? "" : f2(r.fps, 2)) << ",ok\n";
        }

    // ---- Fig. 12: per-frame PSNR.
    std::vector<std::string> plots;
    for (size_t ci = 0; ci < clips.size(); ++ci) {
        const std::string dat = *out_dir + "/" + clips[ci].name + ".psnr.dat";
        const std::string png = *out_dir + "/" + clips[ci].name + ".psnr.png";
        std::vector<const SystemResult*> cols;
        for (const auto& r : results[ci])
            if (r.ran && r.metrics) cols.push_back(&r);
        if (cols.empty()) continue;
        {
            std::ofstream f(dat);
            f << "# frame k, PSNR(I_k, I_k+1) dB (luma) per system:";
            for (auto* r : cols) f << " " << r->system;
            f << "\n";
            const int n = int(refs[ci].psnr.size());
            for (int k = 0; k < n; ++k) {
                f << k + 1;
                for (auto* r : cols) f << " " << f2(k < int(r->metrics->psnr.size()) ? r->metrics->psnr[k] : NAN, 4);
                f << "\n";
            }
        }
        if (!have_gnuplot) {
            note("Fig. 12 plots", "gnuplot not installed (scripts/install-deps.sh installs gnuplot-nox); data in " + dat);
            continue;
        }
        const std::string gp = *out_dir + "/" + clips[ci].name + ".psnr.gp";
        {
            std::ofstream g(gp);
            g << "set terminal pngcairo size 1100,520 font 'Sans,10'\nset output " << quote(png)
              << "\nset title \"Per-frame PSNR between consecutive frames (luma) - " << clips[ci].name
              << "\"\nset xlabel 'frame k'\nset ylabel 'PSNR(I_k, I_{k+1})  [dB]'\nset grid\nset key outside right top\n"
              << "plot ";
            for (size_t j = 0; j < cols.size(); ++j)
                g << (j ? ", " : "") << quote(dat) << " using 1:" << j + 2 << " with lines lw " << (j == 0 ? 2 : 1.5)
                  << " title '" << cols[j]->system << "'";
            g << "\n";
        }
        if (runLogged("gnuplot " + quote(gp), gp + ".log") == 0)
            plots.push_back(png);
        else
            note("Fig. 12 " + clips[ci].name, "gnuplot failed: " + tail(gp + ".log"));
    }

    if (!notes.empty()) {
        md << "\nmissing:\n\n";
        for (const auto& n : notes) md << "- " << n.first << ": " << n.second << "\n";
    }
    if (!plots.empty()) {
        md << "\nFig. 12 (per-frame PSNR):";
        for (const auto& p : plots) md << " " << p;
        md << "\n";
    }
    {
        std::ofstream f(*out_dir + "/tables.md");
        f << md.str();
        if (!f) throw InputError("cannot write '" + *out_dir + "/tables.md'");
    }
    if (!quiet) {
        progressDone();
        std::fputs(md.str().c_str(), stdout);
    }
    return 0;
}

}  // namespace aeroeval::cli
