// analysis_log.hpp — the pass-1 log: plain, versioned text that a person can
// read and pass 2 can replay. Formatting and parsing only; reading and
// writing files is the caller's business (core/ does no I/O).
//
// Format (version 1):
//   aerostab-log 1
//   width 640
//   height 480
//   fps 30000/1001
//   frames 300
//   analysis 480x360
//   param <name> <value>          (analysis settings, one per line)
//   # index time scale angle_rad tx ty matches inliers confidence flags
//   frame 0 0 1 0 0 0 0 0 0 first
//   frame 1 0.0333 1.0002 -0.0013 2.41 -0.73 412 377 0.92 -
//   # object frame track_id x y w h confidence state
//   object 1 3 211.5 80.25 18 9.75 0.8 measured
// `time` is the host's timestamp of the frame in seconds (informational for
// aerohost; hosts that only know time, like frei0r's, find frames by it).
// Motion of frame k maps frame k-1 pixel coordinates (relative to the frame
// centre, full resolution) to frame k's. '#' starts a comment line.
//
// `object` lines (written when moving-object detection ran in pass 1) follow
// the `frame` line they belong to, whose index they repeat: one per reported
// track present in that frame. x y w h is the box in input-frame pixels (x, y
// the top-left corner, pixel i spanning [i, i+1)); track_id >= 1, never
// reused within a log; confidence 0..1; state `measured` (a detection was
// associated in that frame) or `predicted` (the track coasted on its Kalman
// prediction between two measured frames). Only confirmed, moving tracks
// are written. A log without object lines is a log without detection.
//
// Added within version 1 (older logs have neither and still load):
//   times host                    (after `frames`: the `time` column is the host's
//                                  time of each frame in its own unit; `counted`:
//                                  the host had none, it is the arrival number)
//   fingerprints 8x6 rgb          (after the frames: a block grid and what its luma
//                                  came from, `rgb` packed pixels or `y` the Y plane)
//   fingerprint 0 7f80...         (one per frame: the mean luma of each block, row
//                                  by row, 2 hex digits a block)
// and the host's comment lines before the fingerprints. Pass 2 compares a frame
// with its fingerprint to refuse a log of another clip (docs/frei0r.md).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

constexpr int kLogVersion = 1;

enum FrameFlags : uint32_t {
    kFlagNone = 0,
    kFlagFirst = 1u << 0,   // first frame: no previous frame, identity by definition
    kFlagFailed = 1u << 1,  // too few matches/inliers or implausible motion: identity, interpolated in pass 2
    // Why a frame failed, when the analyser can tell (always with kFlagFailed):
    kFlagBlank = 1u << 2,   // too little texture to estimate (uniform, black, blurred)
    kFlagLarge = 1u << 3,   // the fitted motion is too large to be shake (e.g. > 1/4 of the frame)
    // A hard scene cut: frame k shows another scene than k-1. Its motion is
    // identity and pass 2 restarts the camera path here (no smoothing across).
    kFlagCut = 1u << 4,
    // Matched against the last frame with texture before a run of blank
    // frames: the motion spans the gap; pass 2 spreads it over the gap.
    kFlagBridge = 1u << 5,
};

enum class ObjectState : uint8_t { Measured, Predicted };

struct ObjectRecord {
    int track_id = 0;
    double x = 0.0, y = 0.0, w = 0.0, h = 0.0;  // input-frame pixels
    double confidence = 0.0;
    ObjectState state = ObjectState::Measured;
    bool operator==(const ObjectRecord& o) const {
        return track_id == o.track_id && x == o.x && y == o.y && w == o.w && h == o.h && confidence == o.confidence &&
               state == o.state;
    }
};

struct FrameRecord {
    int64_t index = 0;
    double time = 0.0;  // seconds, as the host gave it
    double scale = 1.0, angle = 0.0, tx = 0.0, ty = 0.0;
    int matches = 0;
    int inliers = 0;
    double confidence = 0.0;  // 0..1
    uint32_t flags = kFlagNone;
    std::vector<ObjectRecord> objects;  // moving objects in this frame (may be empty)
    std::vector<uint8_t> fingerprint;   // mean luma per block, row by row; empty in older logs

    Similarity motion() const { return Similarity::from_params(scale, angle, tx, ty); }
    bool operator==(const FrameRecord& o) const;
};

// How the `time` column counts; Unknown in logs written before `times` was.
enum class LogTimes : uint8_t { Unknown, Host, Counted };

// The grid of the frames' fingerprints; cols == 0: the log has none.
struct FingerprintGrid {
    int cols = 0, rows = 0;
    std::string source;  // what the luma came from: "rgb" (packed pixels) or "y" (the Y plane)
    bool operator==(const FingerprintGrid& o) const { return cols == o.cols && rows == o.rows && source == o.source; }
};

struct AnalysisLog {
    int width = 0, height = 0;
    int fps_num = 0, fps_den = 1;
    int analysis_width = 0, analysis_height = 0;
    std::vector<std::pair<std::string, std::string>> params;
    std::vector<FrameRecord> frames;  // frames[i].index == i
    LogTimes times = LogTimes::Unknown;
    FingerprintGrid fingerprints;       // with cols > 0, every frame has cols * rows values
    std::vector<std::string> comments;  // the host's notes, written as '#' lines (never read back)
};

struct LogError : std::runtime_error {
    int line;  // 1-based; 0 when the problem is not on one line
    LogError(int line_no, const std::string& what);
};

// The log's text, handed to `sink` in pieces of about 64 KB as it is made;
// false as soon as the sink returns false (the rest is not formatted).
using LogSink = std::function<bool(std::string_view)>;
bool write_log(const AnalysisLog& log, const LogSink& sink);
// The whole text at once (tests, small logs).
std::string format_log(const AnalysisLog& log);
// Throws LogError naming the line of the first problem.
AnalysisLog parse_log(std::string_view text);

// The same, a line at a time (pass 2 reads a long log from its file without
// holding its text). line(): one line without its '\n'; finish(): after the
// last, LogError when the log is incomplete. Both throw LogError.
class LogParser {
public:
    void line(std::string_view line);
    AnalysisLog finish();

    struct Seen {
        bool magic = false, width = false, height = false, fps = false;
        int64_t declared_frames = -1;
    };

private:
    AnalysisLog log_;
    Seen seen_;
    int line_no_ = 0;
};

}  // namespace aerostab
