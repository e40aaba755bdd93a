// frame_fingerprint.hpp — what a frame looks like, in 48 numbers: the mean
// luma of an 8x6 grid of blocks. Pass 1 records it per frame in the log; pass
// 2 compares, so a log of another clip (or a moved start) is refused at its
// first frame instead of stabilizing with someone else's camera path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace aerostab::plugin {

constexpr int kFingerprintCols = 8, kFingerprintRows = 6;
// Mean absolute difference (8-bit levels) above which a frame is not the one
// analysed. The same host decodes the same file identically (difference 0);
// docs/frei0r.md gives the figures this was set from.
constexpr double kFingerprintTolerance = 4.0;

// Packed pixels (CV_8UC3 B G R, or CV_8UC4 R G B A when `rgba`): luma
// (77 R + 150 G + 29 B) / 256 per pixel.
std::vector<uint8_t> fingerprint_packed(const cv::Mat& pixels, bool rgba);
// A Y plane (CV_8UC1, or CV_16UC1 of `bits` bits, scaled to 8), as it is.
std::vector<uint8_t> fingerprint_luma(const cv::Mat& y, int bits);
// What fingerprints of packed and of planar frames are made from (the log's
// `fingerprints` source): the two are not compared with each other.
inline const char* fingerprint_source(bool planar) { return planar ? "y" : "rgb"; }

// Mean absolute difference per block, in 8-bit levels.
double fingerprint_distance(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

}  // namespace aerostab::plugin
