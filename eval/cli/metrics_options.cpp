#include "metrics_engine.hpp"
#include "parallel.hpp"

namespace aeroeval::cli {

MetricsOptions parseMetricsOptions(const Args& a) {
    MetricsOptions opt;
    opt.threads = a.integer("--threads", defaultThreads());
    if (opt.threads < 1 || opt.threads > 256) throw UsageError("--threads must be 1..256");
    opt.iou = a.num("--iou", 0.2);
    if (!(opt.iou > 0.0 && opt.iou <= 1.0)) throw UsageError("--iou must be in (0, 1]");
    opt.sift.max_features = a.integer("--sift-features", 1000);
    return opt;
}

}  // namespace aeroeval::cli
