// The "deshake" system: ffmpeg's deshake filter (defaults), libx264.
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class DeshakeRunner : public FfmpegFilterRunner {
public:
    DeshakeRunner() : FfmpegFilterRunner("deshake", "this ffmpeg has no deshake filter") {}
    std::string name() const override { return "deshake"; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string&) const override {
        Command c;
        c.shell = "ffmpeg -nostdin -y -v error -i " + in + " -vf deshake" + kX264 + out;
        c.detection_missing = "deshake does no detection";
        return c;
    }
};

}  // namespace

std::unique_ptr<SystemRunner> makeDeshakeRunner() { return std::make_unique<DeshakeRunner>(); }

}  // namespace aeroeval::cli
