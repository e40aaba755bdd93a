#include "aerostab/frame_preparation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace aerostab {

cv::Size analysis_size_for(cv::Size frame_size, int analysis_width) {
    if (analysis_width <= 0 || frame_size.width <= analysis_width) return frame_size;
    const double f = double(analysis_width) / frame_size.width;
    return {analysis_width, std::max(1, static_cast<int>(std::lround(frame_size.height * f)))};
}

cv::Mat analysis_gray(const cv::Mat& frame, cv::Size analysis_size) {
    cv::Mat gray, small;
    switch (frame.channels()) {
        case 1: gray = frame; break;
        case 3: cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY); break;
        case 4: cv::cvtColor(frame, gray, cv::COLOR_RGBA2GRAY); break;
        default: throw std::invalid_argument("unsupported channel count");
    }
    if (analysis_size != frame.size()) cv::resize(gray, small, analysis_size, 0, 0, cv::INTER_AREA);
    else small = gray.clone();  // the caller's buffer is not ours to keep
    return small;
}

}  // namespace aerostab
