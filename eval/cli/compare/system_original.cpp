// The "original" system: the clip itself, measured once as the reference.
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class OriginalRunner : public SystemRunner {
public:
    std::string name() const override { return "original"; }
    SystemResult run(const ClipJob& job) const override {
        SystemResult r;
        r.system = name();
        r.ran = true;
        r.output = job.clip.video;
        r.metrics = job.original;
        r.metrics->features.clear();
        r.detection_missing = "the original has no detections";
        return r;
    }
};

}  // namespace

std::unique_ptr<SystemRunner> makeOriginalRunner() { return std::make_unique<OriginalRunner>(); }

}  // namespace aeroeval::cli
