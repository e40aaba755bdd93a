// The "opencv" system: OpenCV videostab's TwoPassStabilizer, run as
// `aeroeval videostab` in a process of its own (timed like the others).
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class OpencvRunner : public CommandRunner {
public:
    explicit OpencvRunner(std::string aeroeval) : aeroeval_(std::move(aeroeval)) {}
    std::string name() const override { return "opencv"; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string&) const override {
        Command c;
        c.shell = quote(aeroeval_) + " videostab " + in + " " + out + " --quiet";
        c.detection_missing = "OpenCV videostab does no detection";
        return c;
    }

private:
    std::string aeroeval_;
};

}  // namespace

std::unique_ptr<SystemRunner> makeOpencvRunner(const std::string& aeroeval) {
    return std::make_unique<OpencvRunner>(aeroeval);
}

}  // namespace aeroeval::cli
