// aeroeval plot-path — the camera path a stabilizer wrote (measured,
// smoothed, crop limits per axis) as a PNG, with gnuplot.
#include "args.hpp"
#include "commands.hpp"
#include "compare/shell.hpp"
#include "synth_io.hpp"
#include "video_io.hpp"

#include "aeroeval/stab_path_csv.hpp"

#include "aerostab_common/atomic_file.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace aeroeval::cli {

const char* const kPlotPathUsage =
    "usage: aeroeval plot-path PATH.csv -o PATH.png [--title TEXT] [--size WxH]\n"
    "\n"
    "Draws the camera path of a stabilizer's log (aerostab: -p path_csv=FILE in pass 2)\n"
    "in four panels against the frame: x and y (view centre, frame-0 px), angle (deg)\n"
    "and scale. In each: the measured path (thin grey), the smoothed / intended one\n"
    "(thick blue) and the crop limits (shaded band between the dashed lo and hi: the\n"
    "range of the intended value that keeps the crop window inside the frame).\n"
    "Needs gnuplot (pngcairo).\n"
    "\n"
    "PATH.csv:\n"
    "  # aerostab path v1 width=640 height=480 zoom=1.0213 smoother=gaussian\n"
    "  frame,x,y,angle_deg,scale,x_smooth,y_smooth,angle_deg_smooth,scale_smooth,\n"
    "        x_lo,x_hi,y_lo,y_hi,angle_deg_lo,angle_deg_hi,scale_lo,scale_hi\n"
    "  lines starting with '#' are comments (the first one's key=value words go into\n"
    "  the title); columns in any order; a limit may be inf or nan (none drawn).\n"
    "\n"
    "options:\n"
    "  -o, --output PNG   the picture (required); written only when complete\n"
    "  --title TEXT       title (default: the CSV's name)\n"
    "  --size WxH         picture size in pixels (default 1000x1100)\n";

namespace {

const char* const kAxisLabels[4] = {"x  [px]", "y  [px]", "angle  [deg]", "scale"};

StabPathLog readLog(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw InputError("path CSV '" + path + "' cannot be read");
    try {
        return readStabPathCsv(f);
    } catch (const std::runtime_error& e) {
        throw InputError("path CSV '" + path + "': " + e.what());
    }
}

// frame, then per axis: measured, smooth, lo, hi (NaN: gnuplot leaves it out).
void writeData(const std::string& dat, const StabPathLog& log) {
    std::ofstream f(dat);
    for (const StabPathRow& r : log.rows) {
        f << r.frame;
        for (const auto& a : r.axis)
            for (double v : a) f << ' ' << (std::isfinite(v) ? std::to_string(v) : std::string("NaN"));
        f << '\n';
    }
    if (!f) throw InputError("cannot write '" + dat + "'");
}

// A string for a single-quoted gnuplot literal ('' is a quote).
std::string gnuplotString(std::string s) {
    replaceAll(s, "'", "''");
    return "'" + s + "'";
}

// A title as a double-quoted gnuplot string (\n breaks the line).
std::string gnuplotTitle(const std::string& title, const std::string& sub) {
    std::string s;
    for (const char c : sub.empty() ? title : title + "\n" + sub) {
        if (c == '"' || c == '\\') s += '\\';
        s += c == '\n' ? std::string("\\n") : std::string(1, c);
    }
    return "\"" + s + "\"";
}

std::string subtitle(const StabPathLog& log) {
    std::string s;
    for (const auto& [k, v] : log.meta) s += (s.empty() ? "" : "  ") + k + "=" + v;
    return s;
}

void writeScript(const std::string& gp, const std::string& png, const std::string& dat, const std::string& title,
                 const StabPathLog& log, cv::Size size) {
    std::ofstream g(gp);
    const std::string sub = subtitle(log);
    g << "set terminal pngcairo noenhanced size " << size.width << "," << size.height << " font 'Sans,9'\n"
      << "set output " << gnuplotString(png) << "\n"
      << "set multiplot layout 4,1 title " << gnuplotTitle(title, sub) << "\n"
      << "set grid\nset key outside right top\nset lmargin 12\n";
    const std::string d = gnuplotString(dat);
    for (int a = 0; a < 4; ++a) {
        const int m = 2 + 4 * a;  // measured; smooth, lo, hi follow
        g << "set ylabel " << gnuplotString(kAxisLabels[a]) << "\n" << (a == 3 ? "set xlabel 'frame'\n" : "")
          << "plot " << d << " using 1:" << m + 2 << ":" << m + 3
          << " with filledcurves fc rgb '#dce8f5' fs solid 1.0 title 'crop limits', "
          << d << " using 1:" << m + 2 << " with lines dt 2 lc rgb '#6f8fbf' notitle, "
          << d << " using 1:" << m + 3 << " with lines dt 2 lc rgb '#6f8fbf' notitle, "
          << d << " using 1:" << m << " with lines lw 1 lc rgb '#707070' title 'measured', "
          << d << " using 1:" << m + 1 << " with lines lw 3 lc rgb '#1f5fbf' title 'smoothed'\n";
    }
    g << "unset multiplot\n";
    if (!g) throw InputError("cannot write '" + gp + "'");
}

}  // namespace

int runPlotPath(const std::vector<std::string>& argv) {
    const Args a(argv, {"-o", "--output", "--title", "--size"}, {});
    if (a.positional().size() != 1) throw UsageError("give one PATH.csv");
    const std::string csv = a.positional()[0];
    const auto out = a.get("-o") ? a.get("-o") : a.get("--output");
    if (!out) throw UsageError("-o PNG is required");
    const cv::Size size = parseSize(a.str("--size", "1000x1100"));
    const StabPathLog log = readLog(csv);
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
        throw InputError("gnuplot not found on PATH (scripts/install-deps.sh installs gnuplot-nox); no picture written");
    // The data, the script and the picture are temporaries beside OUT until gnuplot succeeds.
    aerostab_common::PendingFile dat(*out + ".dat"), gp(*out + ".gp"), png(*out);
    writeData(dat.temp(), log);
    writeScript(gp.temp(), png.temp(), dat.temp(), a.str("--title", csv), log, size);
    const std::string glog = gp.temp() + ".log";
    const int rc = runLogged("gnuplot " + quote(gp.temp()), glog);
    const std::string tail = logTail(glog);
    std::remove(glog.c_str());
    std::string why;
    if (rc != 0 || !isFile(png.temp())) throw InputError("gnuplot failed: " + tail);
    if (!png.commit(why)) throw InputError("cannot write '" + *out + "': " + why);
    std::printf("aeroeval plot-path: wrote %s (%dx%d, %zu frames)\n", out->c_str(), size.width, size.height,
                log.rows.size());
    return 0;
}

}  // namespace aeroeval::cli
