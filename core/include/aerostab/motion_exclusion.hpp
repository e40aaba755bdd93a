// motion_exclusion.hpp — the stage of the camera estimate that keeps moving
// objects out of the fit (moving_objects.hpp, step 6), in the pattern of
// OpenCV videostab's IOutlierRejector: a small interface, a null
// implementation that leaves nothing out (detection off or not integrated,
// and bridged frames, whose matches start from an older frame), and the
// moving-object detector's.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/feature_detector.hpp"
#include "aerostab/matcher.hpp"

namespace aerostab {

class MovingObjectDetector;

class MotionExclusion {
public:
    virtual ~MotionExclusion() = default;
    // Before RANSAC: the matches that may be fitted (1). min_inliers: the
    // fewest the fit needs (nothing is left out below it).
    virtual std::vector<uint8_t> fit_mask(const Correspondences& m, int min_inliers) const = 0;
    // After RANSAC: the matches moving under this registration of the
    // background (prev -> cur, analysis pixels), to leave out of a re-fit (1).
    virtual std::vector<uint8_t> moving(const Correspondences& m, const Features& cur, const cv::Matx33d& registration,
                                        const std::vector<uint8_t>& inliers) const = 0;
};

// Leaves nothing out.
class NullMotionExclusion final : public MotionExclusion {
public:
    std::vector<uint8_t> fit_mask(const Correspondences& m, int) const override;
    std::vector<uint8_t> moving(const Correspondences& m, const Features&, const cv::Matx33d&,
                                const std::vector<uint8_t>&) const override;
};

// Before RANSAC the detector's exclusion() (moving keypoints of the frame
// before, remembered object regions) as long as min_background_share of the
// matches remain, or at least kMinSpreadKept matches spread over kMinSpread
// of the grid cells the matches occupy (a large mover holding most of the
// keypoints); after RANSAC its candidates under the registration.
class DetectorMotionExclusion final : public MotionExclusion {
public:
    DetectorMotionExclusion(const MovingObjectDetector& detector, double min_background_share)
        : detector_(detector), min_background_share_(min_background_share) {}
    std::vector<uint8_t> fit_mask(const Correspondences& m, int min_inliers) const override;
    std::vector<uint8_t> moving(const Correspondences& m, const Features& cur, const cv::Matx33d& registration,
                                const std::vector<uint8_t>& inliers) const override;

    static constexpr size_t kMinSpreadKept = 40;
    static constexpr double kMinSpread = 0.5;

private:
    const MovingObjectDetector& detector_;
    double min_background_share_;
};

}  // namespace aerostab
