// smoother.hpp — separates intended camera motion from shake. A Smoother
// low-passes each 1-D path signal; ends are extended by odd reflection about
// a line fitted to the end samples (see extend()), so a pan that runs through
// the end of the clip is kept rather than bent towards a standstill.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

class Smoother {
public:
    virtual ~Smoother() = default;
    virtual const char* name() const = 0;
    virtual std::vector<double> smooth(const std::vector<double>& signal) const = 0;
    // Smooths a whole camera path (scale, angle, x, y independently).
    std::vector<Similarity> smooth_path(const std::vector<Similarity>& views) const;
    // The same, shot by shot: each shot [starts[i], starts[i+1]) on its own,
    // so nothing is smoothed across a scene cut (starts: ascending, from 0).
    std::vector<Similarity> smooth_path(const std::vector<Similarity>& views,
                                        const std::vector<size_t>& shot_starts) const;
};

// The paper's median filter over a window of 2*radius+1 frames: removes spikes,
// keeps steps and steady pans.
class MedianSmoother final : public Smoother {
public:
    explicit MedianSmoother(int radius) : radius_(radius) {}
    const char* name() const override { return "median"; }
    std::vector<double> smooth(const std::vector<double>& signal) const override;
private:
    int radius_;
};

// Gaussian low-pass with sigma = radius / 2, kernel truncated at 1.5 * radius
// (3 sigma).
class GaussianSmoother final : public Smoother {
public:
    explicit GaussianSmoother(int radius) : radius_(radius) {}
    const char* name() const override { return "gaussian"; }
    std::vector<double> smooth(const std::vector<double>& signal) const override;
private:
    int radius_;
};

// Median first (outliers, spikes), then Gaussian (the shake that remains).
class MedianGaussianSmoother final : public Smoother {
public:
    explicit MedianGaussianSmoother(int radius) : median_(radius), gauss_(radius) {}
    const char* name() const override { return "median+gaussian"; }
    std::vector<double> smooth(const std::vector<double>& signal) const override;
private:
    MedianSmoother median_;
    GaussianSmoother gauss_;
};

// "median", "gaussian" or "median+gaussian"; nullptr for an unknown name.
std::unique_ptr<Smoother> make_smoother(const std::string& name, int radius);

// `s` with `half` samples added before and after: odd reflection about a line
// fitted to each end, so pans continue and end frames are not pinned.
std::vector<double> extend(const std::vector<double>& s, long half);

}  // namespace aerostab
