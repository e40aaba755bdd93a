#include "compare/path_report.hpp"

#include "video_io.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace aeroeval::cli {
namespace {

std::string f(double v, int digits) { return fixedOrNa(v, digits); }

// The output's scale relative to the original (mean s_t of B_t); the original is 1.
std::string zoomCell(const VideoMetrics& m) {
    if (m.have_crop) return f(m.crop.zoom, 4);
    return m.role == VideoRole::Reference ? "1.0000" : "-";
}

std::string motionCell(const VideoMetrics& m) {
    if (!m.have_motion) return "-";
    return f(m.motion.figure(), 2) + " [" + f(m.motion.static_camera ? m.motion.drift_centre : m.motion.deviation_centre, 2) +
           " / " + f(m.motion.static_camera ? m.motion.drift_corners : m.motion.deviation_corners, 2) + "]";
}

// What the clip's output-motion column means (from the original's figures).
std::string motionKind(const ClipOutcome& o) {
    if (!o.original.have_motion) return "no true path: no output-motion figure";
    return o.original.motion.static_camera
               ? "static camera: output motion = mean drift of the view from its first frame"
               : "moving camera: output motion = mean deviation from the intended path (constant offset allowed)";
}

void clipTable(std::ostream& md, std::ostream& csv, const Clip& clip, const ClipOutcome& o, Notes& notes) {
    md << "\n#### " << clip.name << " (" << motionKind(o) << ")\n\n"
       << "| system | shake px | zoom | real picture % | output motion px [centre / corners] | s/frame |\n"
       << "|---|---|---|---|---|---|\n";
    for (const SystemResult& r : o.results) {
        csv << clip.name << "," << r.system << ",";
        if (!r.ran || !r.metrics) {
            md << "| " << r.system << " | missing | | | | |\n";
            csv << ",,,,,,,,\"missing: " << r.missing << "\"\n";
            notes.add(clip.name + " / " + r.system, r.missing);
            continue;
        }
        const VideoMetrics& m = *r.metrics;
        const bool orig = r.system == "original";
        const double spf = orig || m.frames == 0 ? NAN : r.seconds / m.frames;
        md << "| " << r.system << " | " << (m.have_shake ? f(m.shake.rms, 3) : "-") << " | " << zoomCell(m) << " | "
           << f(100 * m.share_mean, 1) << " | " << motionCell(m) << " | " << (orig ? "-" : f(spf, 3)) << " |\n";
        csv << (m.have_shake ? f(m.shake.rms, 4) : "") << "," << zoomCell(m) << "," << f(m.share_mean, 5) << ",";
        if (m.have_motion)
            csv << (m.motion.static_camera ? "drift" : "deviation") << "," << f(m.motion.figure(), 4) << ","
                << f(m.motion.static_camera ? m.motion.drift_centre : m.motion.deviation_centre, 4) << ","
                << f(m.motion.static_camera ? m.motion.drift_corners : m.motion.deviation_corners, 4) << ","
                << f(m.motion.drift_max, 4) << ",";
        else
            csv << ",,,,,";
        csv << (orig ? "" : f(spf, 5)) << ",ok\n";
    }
}

}  // namespace

std::string writePathTables(const ReportInput& in, Notes& notes) {
    std::ostringstream md;
    md << "\n### Camera path per clip\n\nshake = residual shake px (RMS about the view's 1 s low-pass; registered "
          "to the still, or the true path carried by B_t); zoom = output scale / input scale (mean s_t of B_t, "
          "Liu's cropping inverted); real picture = mean share of each frame showing its input frame; output motion "
          "= how far the view moves against the clip's intended camera (needs the true path; a large mover cannot "
          "fool it); s/frame = wall time of the run per frame (decode + both passes + x264 encode).\n";
    std::ofstream csv(in.out_dir + "/path_tables.csv");
    csv << "clip,system,shake_px,zoom,picture_share_mean,motion_kind,motion_px,motion_centre_px,motion_corners_px,"
           "drift_max_px,seconds_per_frame,status\n";
    for (size_t ci = 0; ci < in.clips.size(); ++ci) clipTable(md, csv, in.clips[ci], in.outcomes[ci], notes);
    if (!csv) throw InputError("cannot write '" + in.out_dir + "/path_tables.csv'");
    std::ofstream f(in.out_dir + "/path_tables.md");
    f << md.str();
    if (!f) throw InputError("cannot write '" + in.out_dir + "/path_tables.md'");
    return md.str();
}

}  // namespace aeroeval::cli
