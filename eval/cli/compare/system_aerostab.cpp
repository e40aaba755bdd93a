// The "aerostab" system: aerohost with the plugin, both passes; with
// integrated detection (Table 2) when aerohost offers --tracks.
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class AerostabRunner : public CommandRunner {
public:
    explicit AerostabRunner(std::shared_ptr<const AerohostProbe> probe) : probe_(std::move(probe)) {}
    std::string name() const override { return "aerostab"; }
    std::string unavailable() const override { return probe_->missing; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string& dir) const override {
        return aerohostCommand(*probe_, in, out, dir, stem());
    }

private:
    std::shared_ptr<const AerohostProbe> probe_;
};

}  // namespace

CommandRunner::Command aerohostCommand(const AerohostProbe& probe, const std::string& in, const std::string& out,
                                       const std::string& dir, const std::string& stem) {
    CommandRunner::Command c;
    c.shell = quote(probe.aerohost) + " -f " + quote(probe.plugin) + " " + in + " -o " + out + " -q --crf 18";
    if (probe.tracks) {
        c.tracks = dir + "/" + stem + ".tracks.txt";
        c.shell += " --tracks " + quote(c.tracks) + " -p detect=integrated";
    } else {
        c.detection_missing = "aerohost has no --tracks option yet (integrated detection not built)";
    }
    return c;
}

std::unique_ptr<SystemRunner> makeAerostabRunner(std::shared_ptr<const AerohostProbe> aerohost) {
    return std::make_unique<AerostabRunner>(std::move(aerohost));
}

}  // namespace aeroeval::cli
