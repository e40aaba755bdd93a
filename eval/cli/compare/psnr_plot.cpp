#include "compare/psnr_plot.hpp"

#include "compare/shell.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace aeroeval::cli {
namespace {

void writeData(const std::string& dat, const std::vector<const SystemResult*>& cols, int pairs) {
    std::ofstream f(dat);
    f << "# frame k, PSNR(I_k, I_k+1) dB (luma) per system:";
    for (auto* r : cols) f << " " << r->system;
    f << "\n";
    for (int k = 0; k < pairs; ++k) {
        f << k + 1;
        for (auto* r : cols) f << " " << fixedOrNa(k < int(r->metrics->psnr.size()) ? r->metrics->psnr[k] : NAN, 4);
        f << "\n";
    }
}

void writeScript(const std::string& gp, const std::string& png, const std::string& dat, const std::string& clip,
                 const std::vector<const SystemResult*>& cols) {
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1100,520 font 'Sans,10'\nset output " << quote(png)
      << "\nset title \"Per-frame PSNR between consecutive frames (luma) - " << clip
      << "\"\nset xlabel 'frame k'\nset ylabel 'PSNR(I_k, I_{k+1})  [dB]'\nset grid\nset key outside right top\n"
      << "plot ";
    for (size_t j = 0; j < cols.size(); ++j)
        g << (j ? ", " : "") << quote(dat) << " using 1:" << j + 2 << " with lines lw " << (j == 0 ? 2 : 1.5)
          << " title '" << cols[j]->system << "'";
    g << "\n";
}

}  // namespace

std::vector<std::string> writePsnrPlots(const ReportInput& in, Notes& notes) {
    std::vector<std::string> plots;
    for (size_t ci = 0; ci < in.clips.size(); ++ci) {
        const std::string& name = in.clips[ci].name;
        const std::string dat = in.out_dir + "/" + name + ".psnr.dat";
        const std::string png = in.out_dir + "/" + name + ".psnr.png";
        std::vector<const SystemResult*> cols;
        for (const auto& r : in.outcomes[ci].results)
            if (r.ran && r.metrics) cols.push_back(&r);
        if (cols.empty()) continue;
        writeData(dat, cols, int(in.outcomes[ci].original.psnr.size()));
        if (!in.have_gnuplot) {
            notes.add("Fig. 12 plots", "gnuplot not installed (scripts/install-deps.sh installs gnuplot-nox); data in " + dat);
            continue;
        }
        const std::string gp = in.out_dir + "/" + name + ".psnr.gp";
        writeScript(gp, png, dat, name, cols);
        if (runLogged("gnuplot " + quote(gp), gp + ".log") == 0)
            plots.push_back(png);
        else
            notes.add("Fig. 12 " + name, "gnuplot failed: " + logTail(gp + ".log"));
    }
    return plots;
}

}  // namespace aeroeval::cli
