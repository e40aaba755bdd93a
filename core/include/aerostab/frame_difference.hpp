// frame_difference.hpp — step 4 of moving_objects.hpp: the recent frames,
// smoothed, with the camera motion between them, and what the
// motion-compensated frame difference D = min(|I_k - I_{k-L}|, |I_k - I_{k-2L}|)
// finds: the box of an object near a seed (refinement, the search around a
// track) and small blobs over the whole frame (the scan).
#pragma once

#include <deque>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/parallax.hpp"

namespace aerostab {

struct MovingObjectParams;

// A blob of the full-frame scan: a mover without keypoints.
struct ScanBlob {
    cv::Rect2d box;       // analysis px
    double score = 0.0;   // mean difference over the threshold
};

class FrameHistory {
public:
    explicit FrameHistory(cv::Size analysis_size) : size_(analysis_size) {}
    // Frame k's grey (analysis resolution); prev_to_cur: the registration of
    // frame k-1 into k (pixels). Without a known motion the history restarts.
    // Keeps the frames the longest lag needs (2 diff_max_lag).
    void push(const cv::Mat& gray, const cv::Matx33d& prev_to_cur, bool motion_ok, int diff_max_lag);

    // Frame-difference box near `seed` (analysis px) for an object moving at
    // `speed` px/frame; false when nothing convincing. Pixels inside `others`
    // (other tracked objects) and outside the seed are not part of it: a
    // neighbour touching the object is not swallowed into its box.
    // strength: the box's mean difference over the threshold. depth: the frame
    // shows parallax, so the lag is at most p.parallax_diff_lag and each
    // reference is first shifted by up to p.parallax_align px to register the
    // ring around the seed (the surface the object is on).
    bool diff_box(const MovingObjectParams& p, const cv::Rect2d& seed, double speed,
                  const std::vector<cv::Rect2d>& others, bool depth, cv::Rect2d& out, double& strength) const;
    // In a frame that shows parallax (fit, sign: ResidualScores::epipole,
    // parallax_sign): whether the picture in `box` moved over the last
    // chain_frames frames as raised structure does or as a mover
    // (classify_patch_motion); speed (px/frame) sets how far to look.
    PatchMotion patch_motion(const MovingObjectParams& p, const EpipoleFit& fit, int sign, const cv::Rect2d& box,
                             double speed) const;
    // Full-frame scan (MovingObjectParams::scan): blobs away from `taken` boxes.
    std::vector<ScanBlob> scan(const MovingObjectParams& p, const std::vector<cv::Rect2d>& taken) const;

private:
    struct Past {
        cv::Mat gray;       // smoothed, analysis resolution
        cv::Matx33d to_next = cv::Matx33d::eye(); // this frame -> the next one (pixels)
    };
    // Reference frame l back, warped into `window` of the current frame (and its validity mask).
    void warp_reference(int l, const cv::Rect& window, cv::Mat& ref, cv::Mat& valid) const;
    // The same, shifted by up to `align` px so that the ring around `seed` registers best.
    void aligned_reference(int l, const cv::Rect& window, const cv::Rect2d& seed, int align, cv::Mat& ref,
                           cv::Mat& valid) const;
    // D over `window` for the lags l1 <= l2, zero where a reference is invalid
    // (align > 0: with the references aligned around `seed`).
    void difference(const cv::Rect& window, int l1, int l2, cv::Mat& d, cv::Mat& valid, const cv::Rect2d& seed = {},
                    int align = 0) const;

    cv::Size size_;
    std::deque<Past> history_;  // frames k, k-1, ... (front = current)
};

}  // namespace aerostab
