#include "aerostab/border_filler.hpp"

#include <opencv2/imgproc.hpp>

namespace aerostab {

void BlackBorder::warp(const cv::Mat& in, cv::Mat& out, const cv::Matx23d& m, int interpolation,
                       const cv::Scalar& black) const {
    cv::warpAffine(in, out, m, in.size(), interpolation, cv::BORDER_CONSTANT, black);
}

void ReplicateBorder::warp(const cv::Mat& in, cv::Mat& out, const cv::Matx23d& m, int interpolation,
                           const cv::Scalar&) const {
    cv::warpAffine(in, out, m, in.size(), interpolation, cv::BORDER_REPLICATE);
}

std::unique_ptr<BorderFiller> make_border_filler(const std::string& name) {
    if (name == "black") return std::make_unique<BlackBorder>();
    if (name == "replicate" || name == "crop") return std::make_unique<ReplicateBorder>();
    return nullptr;
}

}  // namespace aerostab
