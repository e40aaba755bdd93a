// The "after" system: detection after stabilization (the paper's §5.3.1
// baseline, Table 3): aerohost with -p detect=after, or any command given
// as --after-cmd TEMPLATE.
#include "compare/shell.hpp"
#include "compare/system_runner.hpp"

namespace aeroeval::cli {
namespace {

class AfterRunner : public CommandRunner {
public:
    AfterRunner(std::shared_ptr<const AerohostProbe> probe, std::optional<std::string> tmpl, bool tracks_in_output)
        : probe_(std::move(probe)), template_(std::move(tmpl)), tracks_in_output_(tracks_in_output) {}
    std::string name() const override { return "after"; }
    std::string unavailable() const override {
        if (template_ || probe_->after) return {};
        return !probe_->missing.empty() ? probe_->missing
                                        : "no after-stabilization detection baseline (aerohost/plugin offer no "
                                          "--tracks with -p detect=after; give --after-cmd TEMPLATE)";
    }
    bool tracksInOutput() const override { return tracks_in_output_; }

protected:
    Command command(const std::string& in, const std::string& out, const std::string& dir) const override {
        Command c;
        c.tracks = dir + "/" + name() + ".tracks.txt";
        c.shell = template_ ? *template_
                            : "{aerohost} -f {plugin} {in} -o {out} -q --crf 18 --tracks {tracks} -p detect=after";
        replaceAll(c.shell, "{in}", in);
        replaceAll(c.shell, "{out}", out);
        replaceAll(c.shell, "{tracks}", quote(c.tracks));
        replaceAll(c.shell, "{aerohost}", quote(probe_->aerohost));
        replaceAll(c.shell, "{plugin}", quote(probe_->plugin));
        return c;
    }

private:
    std::shared_ptr<const AerohostProbe> probe_;
    std::optional<std::string> template_;
    bool tracks_in_output_;
};

}  // namespace

std::unique_ptr<SystemRunner> makeAfterRunner(std::shared_ptr<const AerohostProbe> aerohost,
                                              std::optional<std::string> after_cmd, bool tracks_in_output) {
    return std::make_unique<AfterRunner>(std::move(aerohost), std::move(after_cmd), tracks_in_output);
}

}  // namespace aeroeval::cli
