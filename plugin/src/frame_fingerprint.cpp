#include "frame_fingerprint.hpp"

#include <cstdlib>

namespace aerostab::plugin {

namespace {

// Block means of a w x h image whose pixel (x, y) has luma luma(row y, x).
template <typename RowLuma>
std::vector<uint8_t> block_means(int w, int h, RowLuma luma) {
    constexpr int kCells = kFingerprintCols * kFingerprintRows;
    std::vector<uint64_t> sum(kCells, 0);
    std::vector<uint32_t> count(kCells, 0);
    std::vector<int> column(static_cast<size_t>(w));
    for (int x = 0; x < w; ++x) column[static_cast<size_t>(x)] = x * kFingerprintCols / w;
    for (int y = 0; y < h; ++y) {
        const int row = (y * kFingerprintRows / h) * kFingerprintCols;
        for (int x = 0; x < w; ++x) {
            const int cell = row + column[static_cast<size_t>(x)];
            sum[static_cast<size_t>(cell)] += luma(y, x);
            ++count[static_cast<size_t>(cell)];
        }
    }
    std::vector<uint8_t> s(kCells, 0);
    for (size_t i = 0; i < s.size(); ++i)
        s[i] = static_cast<uint8_t>(count[i] ? (sum[i] + count[i] / 2) / count[i] : 0);
    return s;
}

// The first of `n` pixels that block_means puts in block `c` of `cells`
// (pixel x is in block x * cells / n).
int block_start(int c, int cells, int n) { return (c * n + cells - 1) / cells; }

}  // namespace

std::vector<uint8_t> fingerprint_packed(const cv::Mat& pixels, bool rgba) {
    const int bpp = static_cast<int>(pixels.elemSize());
    const int r = rgba ? 0 : 2, b = rgba ? 2 : 0;
    return block_means(pixels.cols, pixels.rows, [&](int y, int x) {
        const uint8_t* p = pixels.ptr<uint8_t>(y) + static_cast<size_t>(x) * bpp;
        return (77u * p[r] + 150u * p[1] + 29u * p[b]) >> 8;
    });
}

std::vector<uint8_t> fingerprint_luma(const cv::Mat& y, int bits) {
    if (y.depth() == CV_8U) {
        // The same means as block_means, each block summed by cv::sum
        // (vectorized): the pixel loop cost 2.5 ms a 1080p frame in pass 1's
        // calling thread.
        std::vector<uint8_t> s(static_cast<size_t>(kFingerprintCols * kFingerprintRows), 0);
        for (int r = 0; r < kFingerprintRows; ++r) {
            const int y0 = block_start(r, kFingerprintRows, y.rows), y1 = block_start(r + 1, kFingerprintRows, y.rows);
            for (int c = 0; c < kFingerprintCols; ++c) {
                const int x0 = block_start(c, kFingerprintCols, y.cols), x1 = block_start(c + 1, kFingerprintCols, y.cols);
                const uint64_t n = static_cast<uint64_t>(x1 - x0) * static_cast<uint64_t>(y1 - y0);
                if (n == 0) continue;
                const auto sum = static_cast<uint64_t>(cv::sum(y(cv::Rect(x0, y0, x1 - x0, y1 - y0)))[0]);
                s[static_cast<size_t>(r * kFingerprintCols + c)] = static_cast<uint8_t>((sum + n / 2) / n);
            }
        }
        return s;
    }
    const int shift = bits - 8;
    return block_means(y.cols, y.rows, [&](int r, int x) { return unsigned(y.ptr<uint16_t>(r)[x]) >> shift; });
}

double fingerprint_distance(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    if (a.size() != b.size() || a.empty()) return 255.0;
    int d = 0;
    for (size_t i = 0; i < a.size(); ++i) d += std::abs(int(a[i]) - int(b[i]));
    return double(d) / double(a.size());
}

}  // namespace aerostab::plugin
