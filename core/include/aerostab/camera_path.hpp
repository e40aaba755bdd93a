// camera_path.hpp — from frame-to-frame motions to the camera path and the
// per-frame corrections. A "view" W_k maps frame k's centred pixel
// coordinates to frame 0's: W_0 = I, W_k = W_{k-1} * M_k^-1.
// With the intended (smoothed) views V_k, the correction that takes frame k
// to the stabilized output is C_k = V_k^-1 * W_k (intended x actual^-1 in the
// frame-to-world convention of the paper).
#pragma once

#include <vector>

#include "aerostab/analysis_log.hpp"
#include "aerostab/similarity.hpp"

namespace aerostab {

// Frame-to-frame motions of a log, with failed frames replaced by the mean of
// the nearest good motions before and after them in the same shot (or
// identity if none). First frames and scene cuts are identity.
std::vector<Similarity> usable_motions(const std::vector<FrameRecord>& frames);

// The first frame of every shot: 0 and each scene cut (kFlagCut), ascending.
// The camera path is smoothed shot by shot, never across a cut.
std::vector<size_t> shot_starts(const std::vector<FrameRecord>& frames);

std::vector<Similarity> accumulate_views(const std::vector<Similarity>& motions);

std::vector<Similarity> corrections(const std::vector<Similarity>& views, const std::vector<Similarity>& intended);

// A path as four signals: log-scale, unwrapped angle, x, y (the view centre's
// position in frame-0 pixels). Smoothers work on these.
struct PathSignals {
    std::vector<double> log_scale, angle, x, y;
};
PathSignals to_signals(const std::vector<Similarity>& views);
std::vector<Similarity> from_signals(const PathSignals& s);

}  // namespace aerostab
