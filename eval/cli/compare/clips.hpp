// clips.hpp — the clips `aeroeval compare` runs the systems on: rendered
// from synth scenes (--make-clips) or found on disk, with their sidecars.
#pragma once

#include "args.hpp"

#include <string>
#include <vector>

namespace aeroeval::cli {

struct Clip {
    std::string name;   // file name without extension: the tables' row and DIR/NAME/
    std::string video;
    std::string truth;  // NAME.path.csv (synth's true path), or ""
    std::string gt;     // NAME.gt.txt (MOT ground truth of the movers), or ""
    std::string still;  // NAME.still.* or --image; "" for scenes with depth
};

// Renders each scene of --make-clips into out_dir/clips (scene i with seed
// --seed + i); returns the videos. None without --make-clips.
std::vector<std::string> makeClips(const Args& a, const std::string& out_dir, bool quiet);

// Video files and directories (every .mp4/.mkv/.mov/.avi in them, sorted) as clips.
std::vector<Clip> findClips(const std::vector<std::string>& paths, const std::string& default_still);

}  // namespace aeroeval::cli
