#include "frame_times.hpp"

#include <algorithm>
#include <cmath>

#include "number_text.hpp"

namespace aerostab::plugin {

FrameTimes::FrameTimes(const AnalysisLog& log, const std::string& name) {
    if (log.frames.empty()) {
        error_ = name + " has no frames";
        return;
    }
    for (const auto& f : log.frames) times_.push_back(f.time);
    for (size_t i = 1; i < times_.size(); ++i)
        if (!(times_[i] > times_[i - 1])) {
            error_ = name + ": frame times are not increasing at frame " + std::to_string(i) +
                     " (a log made by another kind of host?)";
            return;
        }
    if (times_.size() > 1) {
        std::vector<double> d;
        for (size_t i = 1; i < times_.size(); ++i) d.push_back(times_[i] - times_[i - 1]);
        std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
        interval_ = d[d.size() / 2];
    }
}

bool FrameTimes::find(double time, int64_t& index, std::string& why) const {
    const auto& t = times_;
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    size_t i = static_cast<size_t>(it - t.begin());
    if (i == t.size() || (i > 0 && time - t[i - 1] < t[i] - time)) --i;
    // Half a frame beyond the first or last analysed frame is outside the clip.
    const double slack = interval_ > 0.0 ? 0.5 * interval_ : 1e-6 * std::max(1.0, std::fabs(time));
    if (!(time >= t.front() - slack && time <= t.back() + slack)) {
        why = "time " + number_text(time) + " is outside the log's frames (" + std::to_string(t.size()) + " frames, times " +
              number_text(t.front()) + ".." + number_text(t.back()) +
              "): the log is from another clip or range, or from another host";
        return false;
    }
    index = static_cast<int64_t>(i);
    return true;
}

}  // namespace aerostab::plugin
