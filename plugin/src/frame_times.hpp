// frame_times.hpp — finding a log frame by its time, for hosts that know a
// frame's time but not its index (frei0r). Pass 1 recorded each frame's
// time in the host's own unit; pass 2 in the same host gives the same times,
// so the nearest recorded time is the frame, whatever the unit and offset.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "aerostab/analysis_log.hpp"

namespace aerostab::plugin {

class FrameTimes {
public:
    // `name` (the log's path) is for the messages.
    FrameTimes(const AnalysisLog& log, const std::string& name);

    // "" when the log's times can be searched, else why not (no frames, or
    // times that do not increase).
    const std::string& error() const { return error_; }
    // The frame with the nearest time; false (with `why`) when `time` lies
    // more than half a frame interval outside the log's frames.
    bool find(double time, int64_t& index, std::string& why) const;

private:
    std::vector<double> times_;
    double interval_ = 0.0;  // median time step
    std::string error_;
};

}  // namespace aerostab::plugin
