// The "vidstab" system: ffmpeg's vidstabdetect then vidstabtransform
// (libvidstab defaults), libx264.
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class VidstabRunner : public FfmpegFilterRunner {
public:
    VidstabRunner()
        : FfmpegFilterRunner("vidstabdetect", "this ffmpeg has no vidstabdetect filter (built without libvidstab)") {}
    std::string name() const override { return "vidstab"; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string& dir) const override {
        const std::string trf = quote(dir + "/vidstab.trf");
        Command c;
        c.shell = "ffmpeg -nostdin -y -v error -i " + in + " -vf vidstabdetect=result=" + trf + " -f null - && " +
                  "ffmpeg -nostdin -y -v error -i " + in + " -vf vidstabtransform=input=" + trf + kX264 + out;
        c.detection_missing = "vid.stab does no detection";
        return c;
    }
};

}  // namespace

std::unique_ptr<SystemRunner> makeVidstabRunner() { return std::make_unique<VidstabRunner>(); }

}  // namespace aeroeval::cli
