// neighbour_fill.hpp — full-frame output (border=fill): the output pixels
// that the current frame does not cover are filled from the nearest frames
// in time, past and future within a window, each warped into the output by
// the camera motion pass 1 measured. The sources are composited nearest
// first with a feathered weight (the distance to the source's edge, so seams
// are soft); what no frame covers falls back to a chosen mode. Regions of
// moving objects (boxes, dilated) are left out of the other frames, so a
// vehicle is never pasted into the border as a ghost.
//
// The frames are held in a ring: at most 2*window+1 copies of full-resolution
// input frames. With `future` the output of frame k needs frames up to
// k+window, so it lags the input by delay() frames; without it (one-in,
// one-out hosts, frei0r) only past frames fill.
//
// Every output frame has a validity mask (one byte a luma pixel): kMaskCurrent
// where the current frame covers it, kMaskFilled where other frames do,
// kMaskEmpty where only the fallback painted.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/planar.hpp"
#include "aerostab/similarity.hpp"

namespace aerostab {

constexpr uint8_t kMaskEmpty = 0, kMaskFilled = 1, kMaskCurrent = 2;

struct FillParams {
    int window = 10;                      // frames before and after the current one that may fill it
    std::string fallback = "extrapolate"; // what no frame covers: extrapolate | replicate | black
    int feather = 3;                      // px: width of the soft seam at a source's edge
    double object_margin = 8.0;           // px: moving-object boxes grow by this before they are left out
};

// Throws std::invalid_argument for a bad window, feather, margin or fallback.
void check_fill_params(const FillParams& p);

// What the filler knows of each frame of the clip (from the render plan).
struct FillFrame {
    Similarity view;        // W_k: frame k's centred pixels -> frame 0's
    Similarity correction;  // C_k: frame k -> output (zoom included)
    int shot = 0;           // frames fill each other only within a shot
    bool usable = true;     // false: its motion was not measured (interpolated); it fills no other frame
    std::vector<cv::Rect2d> excluded;  // moving-object boxes, input pixels (edge convention)
};

class NeighbourFill {
public:
    // planes: the geometry of each plane of a frame (empty: a packed frame,
    // one 8-bit plane of 1, 3 or 4 channels whose black is packed_black).
    // future: fill from later frames too (the caller holds delay() frames).
    NeighbourFill(const FillParams& p, std::vector<FillFrame> frames, int width, int height,
                  std::vector<PlaneGeometry> planes, int interpolation, bool future);
    // How many frames the output lags the input (window with future, else 0).
    int delay() const { return future_ ? params_.window : 0; }
    int64_t frame_count() const { return static_cast<int64_t>(frames_.size()); }
    // Copies frame `index` (its planes, or one packed Mat) into the ring;
    // frames farther than the window from it leave the ring.
    void push(const std::vector<cv::Mat>& planes, int64_t index);
    // Whether frame k is in the ring.
    bool holds(int64_t k) const;
    // Renders frame k (which must be in the ring) into out (allocated when
    // empty or of another size) and, when mask is not null, its validity
    // mask (CV_8U, frame size).
    void render(int64_t k, std::vector<cv::Mat>& out, cv::Mat* mask) const;
    // Bytes the ring holds now (frames and their weight maps).
    size_t ring_bytes() const;

private:
    struct Held {
        int64_t index = 0;
        std::vector<cv::Mat> planes;
        cv::Mat weight;  // CV_8U luma size: 255 * min(1, distance to the edge or an excluded box / feather)
    };
    const Held* find(int64_t k) const;
    cv::Mat weight_of(const FillFrame& f, bool with_objects) const;
    cv::Matx23d map(int64_t from, int64_t to) const;  // frame `from` pixels -> output of `to`
    // How a source frame covers output rectangle r (inv: output -> source
    // pixels), from its corners: not at all, with full weight everywhere, or partly.
    enum class Cover { None, Full, Partial };
    Cover cover(const cv::Matx23d& inv, const cv::Rect& r, const FillFrame& f) const;
    // render()'s phases (neighbour_fill.cpp).
    struct Job;
    struct Tile;
    Job start_job(int64_t k, std::vector<cv::Mat>& out) const;
    bool open_tile(const Job& job, const std::vector<cv::Mat>& out, Tile& t) const;
    void add_planes(const Job& job, const std::vector<cv::Mat>& src, const cv::Matx23d& m,
                    const std::vector<cv::Mat>& out, Tile& t) const;
    void composite_sources(const Job& job, const std::vector<cv::Mat>& out, Tile& t) const;
    void finish_tile(Job& job, std::vector<cv::Mat>& out, Tile& t) const;
    // Paints the empty pixels (inside `rects`, luma pixels) by the fallback mode.
    void fall_back(const cv::Mat& empty, const std::vector<cv::Rect>& rects, const std::vector<PlaneGeometry>& geo,
                   const std::vector<cv::Size>& psize, const std::vector<cv::Mat>& current, const cv::Matx23d& mk,
                   std::vector<cv::Mat>& out) const;

    FillParams params_;
    std::vector<FillFrame> frames_;
    int width_, height_;
    std::vector<PlaneGeometry> planes_;
    bool packed_;
    int interpolation_;
    bool future_;
    cv::Mat base_weight_;  // the weight of a frame without excluded boxes
    std::deque<Held> ring_;
};

}  // namespace aerostab
