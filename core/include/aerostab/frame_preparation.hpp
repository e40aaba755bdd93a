// frame_preparation.hpp — what every analysis does to an input frame first:
// its grey copy at the analysis resolution.
#pragma once

#include <opencv2/core.hpp>

namespace aerostab {

// frame_size, or analysis_width wide (the height in proportion, at least 1)
// when wider than that; analysis_width 0 = full size.
cv::Size analysis_size_for(cv::Size frame_size, int analysis_width);

// frame (8-bit, 1, 3 (BGR) or 4 (RGBA/BGRA) channels; the caller checks its
// size) as grey at analysis_size (INTER_AREA), in its own buffer. Throws
// std::invalid_argument on another channel count.
cv::Mat analysis_gray(const cv::Mat& frame, cv::Size analysis_size);

}  // namespace aerostab
