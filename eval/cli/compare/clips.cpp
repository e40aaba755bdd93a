#include "compare/clips.hpp"

#include "commands.hpp"
#include "compare/shell.hpp"
#include "progress.hpp"
#include "video_io.hpp"

#include "aeroeval/world3d.hpp"

#include "aerostab_common/paths.hpp"

#include <algorithm>
#include <dirent.h>

namespace aeroeval::cli {
namespace {

bool isLargeMoverScene(const std::string& s) { return s == "large-mover" || s == "large-mover-pan"; }

using aerostab_common::base_name;
using aerostab_common::strip_extension;

Clip clipOf(const std::string& v, const std::string& default_still) {
    Clip c;
    c.video = v;
    c.name = strip_extension(base_name(v));
    const std::string b = strip_extension(v);
    if (isFile(b + ".path.csv")) c.truth = b + ".path.csv";
    if (isFile(b + ".gt.txt")) c.gt = b + ".gt.txt";
    for (const char* ext : {".still.jpg", ".still.png", ".still.jpeg"})
        if (c.still.empty() && isFile(b + ext)) c.still = b + ext;
    // A clip with depth (a .structure.txt sidecar: synth's forward, orbit,
    // low-hover) does not register to the still: its residual shake comes
    // from the ground-plane path (carried over by B_t) instead.
    // Nor does a large-mover clip (a .world.png sidecar): its world is not
    // the still, and the mover would fool a registration to it.
    if (c.still.empty() && !isFile(b + ".structure.txt") && !isFile(b + ".world.png")) c.still = default_still;
    return c;
}

// The videos of a directory, sorted; synth's unfinished "*.part.*" left out.
std::vector<std::string> videosIn(const std::string& p) {
    std::vector<std::string> files;
    if (DIR* d = ::opendir(p.c_str())) {
        while (dirent* e = ::readdir(d)) {
            const std::string n = e->d_name;
            const std::string ext = n.size() > 4 ? n.substr(n.size() - 4) : "";
            // Hidden names are temporaries (aerostab_common::PendingFile).
            if ((ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".avi") && n[0] != '.' &&
                n.find(".part.") == std::string::npos && isFile(p + "/" + n))
                files.push_back(p + "/" + n);
        }
        ::closedir(d);
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

std::vector<std::string> makeClips(const Args& a, const std::string& out_dir, bool quiet) {
    std::vector<std::string> videos;
    const auto scenes = a.get("--make-clips");
    if (!scenes) return videos;
    const auto image = a.get("--image");
    if (!image) throw UsageError("--make-clips needs --image STILL");
    const std::string cdir = out_dir + "/clips";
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
        if (isLargeMoverScene(sc)) sa.insert(sa.end(), {"--world-out", base + ".world.png"});
        const int rc = runSynth(sa);
        if (rc != 0) throw InputError("synth of scene '" + sc + "' failed");
        videos.push_back(base + ".mp4");
    }
    return videos;
}

std::vector<Clip> findClips(const std::vector<std::string>& paths, const std::string& default_still) {
    std::vector<Clip> clips;
    for (const std::string& p : paths) {
        if (isDir(p)) {
            const std::vector<std::string> files = videosIn(p);
            if (files.empty()) throw InputError("no video files in directory '" + p + "'");
            for (const auto& f : files) clips.push_back(clipOf(f, default_still));
        } else if (isFile(p)) {
            clips.push_back(clipOf(p, default_still));
        } else {
            throw InputError("clip '" + p + "' does not exist");
        }
    }
    return clips;
}

}  // namespace aeroeval::cli
