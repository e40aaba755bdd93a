// The "aerostab:NAME" systems of compare --variants: aerostab's command with
// extra plugin parameters; {vidstab_zoom} in them becomes the zoom vid.stab's
// output shows on the same clip (so vidstab runs before them).
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace aeroeval::cli {
namespace {

const char* const kVidstabZoom = "{vidstab_zoom}";

// vid.stab's zoom on this clip (mean s_t of its B_t), or why there is none.
bool vidstabZoom(const ClipJob& job, double& zoom, std::string& why) {
    if (job.earlier)
        for (const SystemResult& r : *job.earlier) {
            if (r.system != "vidstab") continue;
            if (!r.ran || !r.metrics) {
                why = "vidstab did not run on this clip (" + r.missing + ")";
                return false;
            }
            zoom = r.metrics->crop.zoom;
            if (r.metrics->have_crop && std::isfinite(zoom)) return true;
            why = "vidstab's output does not register with the clip (no zoom)";
            return false;
        }
    why = "vidstab has not run on this clip (put it in --systems)";
    return false;
}

class VariantRunner : public CommandRunner {
public:
    VariantRunner(std::shared_ptr<const AerohostProbe> probe, std::string name, std::string params)
        : probe_(std::move(probe)), name_(std::move(name)), params_(std::move(params)) {}
    std::string name() const override { return "aerostab:" + name_; }
    std::string stem() const override { return "aerostab_" + name_; }
    std::string unavailable() const override { return probe_->missing; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string& dir) const override {
        Command c = aerohostCommand(*probe_, in, out, dir, stem());
        std::istringstream words(params_);
        std::string w;
        while (words >> w) c.shell += " " + quote(w);
        return c;
    }
    Command commandFor(const ClipJob& job, const std::string& in, const std::string& out) const override {
        Command c = command(in, out, job.dir);
        if (c.shell.find(kVidstabZoom) == std::string::npos) return c;
        double zoom = 0;
        std::string why;
        if (!vidstabZoom(job, zoom, why)) {
            c.cannot = "needs {vidstab_zoom}: " + why;
            return c;
        }
        // The plugin's fixed zoom is >= 1; vid.stab's can be a hair below by measurement noise.
        char z[32];
        std::snprintf(z, sizeof z, "%.4f", std::max(zoom, 1.0));
        replaceAll(c.shell, kVidstabZoom, z);
        return c;
    }

private:
    std::shared_ptr<const AerohostProbe> probe_;
    std::string name_, params_;
};

}  // namespace

std::unique_ptr<SystemRunner> makeVariantRunner(std::shared_ptr<const AerohostProbe> aerohost, const std::string& name,
                                                const std::string& params) {
    return std::make_unique<VariantRunner>(std::move(aerohost), name, params);
}

}  // namespace aeroeval::cli
