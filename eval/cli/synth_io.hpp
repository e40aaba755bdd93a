// synth_io.hpp — what both synth renderers (planar cmd_synth.cpp, with depth
// cmd_synth3d.cpp) take from the command line and write beside the clip.
#pragma once

#include "args.hpp"
#include "aerostab_media/media.hpp"

#include "aeroeval/camera.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/movers.hpp"
#include "aeroeval/synth.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace aeroeval::cli {

struct SynthFiles {
    std::string image;  // --image STILL
    std::string out;    // -o / --output
};

// --image and -o (required, no positional arguments); throws UsageError.
SynthFiles parseSynthFiles(const Args& a);
// "WxH", each side 16..8192; throws UsageError naming --size.
cv::Size parseSize(const std::string& s);
// --size WxH (each side 16..8192), --frames, --fps and --seed S (>= 0) over the given defaults.
void parseClipShape(const Args& a, cv::Size& size, int& frames, double& fps, uint64_t& seed);
// --vehicles, --people, --parked, --large over the given counts (checked by the renderers).
void parseMoverCounts(const Args& a, MoverConfig& m);
// --crf (0..51, default 20), after checking the clip's frame count and rate.
int parseCrf(const Args& a, int frames, double fps);

// The planar synth's command line (cmd_synth.cpp): its options, and the clip
// they describe (--scene first, the explicit options over it); throws UsageError.
Args synthArgs(const std::vector<std::string>& argv);
void parseSynthConfig(const Args& a, SynthConfig& cfg, MoverConfig& mc);

// A MOT ground-truth row of frame k (0-based) for a box in cv::Rect
// convention (MOT's left/top are 1-based).
MotRow motRow(int k, int id, const cv::Rect2d& box, double consider, int cls, double visibility);
// A mover's row: class 3 (car) or 1 (pedestrian); parked ones are considered.
MotRow objectRow(const ObjectBox& b, int k);

// Ground truth rows (MOT GT format) and the path CSV; throw InputError.
void writeGroundTruth(const std::string& path, const std::vector<MotRow>& rows);
void writePathFile(const std::string& path, const std::vector<Mat3>& truth, const std::vector<Mat3>& intended);

// The size of a file in MB (0 if it cannot be read), for the summary line.
double fileMegabytes(const std::string& path);

}  // namespace aeroeval::cli
