// feature_detector.hpp — keypoints and descriptors of one grayscale frame.
// Detections are spread over a grid of cells so that one textured corner
// cannot take the whole budget (and with it, the motion estimate).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace aerostab {

struct Features {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;          // one row per keypoint
    int norm = cv::NORM_L2;       // distance the descriptors are compared with
};

struct DetectorParams {
    int max_features = 1000;  // cap per frame
    int grid_cols = 8;        // cells across; rows follow the aspect ratio
    double contrast_threshold = 0.02;  // SIFT: lower than OpenCV's 0.04, aerial views are low-contrast
};

class FeatureDetector {
public:
    virtual ~FeatureDetector() = default;
    virtual const char* name() const = 0;
    virtual Features detect(const cv::Mat& gray) = 0;
};

// SIFT (OpenCV features2d), as in the paper.
class SiftDetector final : public FeatureDetector {
public:
    explicit SiftDetector(const DetectorParams& p);
    const char* name() const override { return "sift"; }
    Features detect(const cv::Mat& gray) override;
private:
    DetectorParams params_;
    cv::Ptr<cv::SIFT> sift_;
};

// ORB: binary descriptors, several times faster, less precise.
class OrbDetector final : public FeatureDetector {
public:
    explicit OrbDetector(const DetectorParams& p);
    const char* name() const override { return "orb"; }
    Features detect(const cv::Mat& gray) override;
private:
    DetectorParams params_;
    cv::Ptr<cv::ORB> orb_;
};

std::unique_ptr<FeatureDetector> make_feature_detector(const std::string& name, const DetectorParams& p);

// Indices of all keypoints in the order they should be taken: every grid
// cell gives its strongest before any gives its second.
std::vector<int> spread_order(const std::vector<cv::KeyPoint>& kps, cv::Size size, int grid_cols);

// Keeps at most `max_total` keypoints, the strongest of each grid cell first,
// so the survivors cover the frame. Returns the indices kept, in input order.
std::vector<int> select_spread(const std::vector<cv::KeyPoint>& kps, cv::Size size, int grid_cols, int max_total);

}  // namespace aerostab
