#include "aeroeval/photometric_validity.hpp"

#include "aeroeval/still_registration.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace aeroeval {

cv::Mat photometricValidMask(const cv::Mat& frame, const cv::Mat& truth, const PhotometricOptions& opt) {
    if (frame.size() != truth.size()) throw std::invalid_argument("photometricValidMask: the sizes differ");
    cv::Mat a, b;
    toGray(frame).convertTo(a, CV_32F);
    toGray(truth).convertTo(b, CV_32F);
    if (opt.blur_sigma > 0) {
        cv::GaussianBlur(a, a, cv::Size(0, 0), opt.blur_sigma, 0, cv::BORDER_REPLICATE);
        cv::GaussianBlur(b, b, cv::Size(0, 0), opt.blur_sigma, 0, cv::BORDER_REPLICATE);
    }
    cv::Mat d;
    cv::absdiff(a, b, d);
    return d <= opt.tolerance;
}

}  // namespace aeroeval
