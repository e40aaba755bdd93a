#include "compare/report.hpp"

#include "compare/path_report.hpp"
#include "compare/psnr_plot.hpp"
#include "video_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace aeroeval::cli {
namespace {

std::string f2(double v, int digits = 2) { return fixedOrNa(v, digits); }

// n empty Markdown table cells.
std::string emptyCells(int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "  |";
    return s;
}

bool measured(const SystemResult& r) { return r.ran && r.metrics.has_value(); }

void table1(std::ostream& md, const ReportInput& in, Notes& notes) {
    md << "### Table 1 - ITF (dB, luma; in brackets: over pixels that are real picture in both frames)\n\n| clip |";
    for (const auto& s : in.systems) md << " " << s << " |";
    md << "\n|---|";
    for (size_t i = 0; i < in.systems.size(); ++i) md << "---|";
    md << "\n";
    std::ofstream t1(in.out_dir + "/table1_itf.csv");
    t1 << "clip,system,itf_db,itf_picture_db,itf_gain_db,status\n";
    for (size_t ci = 0; ci < in.clips.size(); ++ci) {
        const std::string& clip = in.clips[ci].name;
        md << "| " << clip << " |";
        const VideoMetrics& ref = in.outcomes[ci].original;
        for (const SystemResult& r : in.outcomes[ci].results) {
            if (measured(r)) {
                md << " " << f2(r.metrics->itf) << " [" << f2(r.metrics->itf_picture) << "] |";
            } else {
                md << " missing |";
                notes.add(clip + " / " + r.system, r.missing);
            }
            t1 << clip << "," << r.system << ",";
            if (measured(r))
                t1 << f2(r.metrics->itf, 4) << "," << f2(r.metrics->itf_picture, 4) << ","
                   << f2(r.metrics->itf - ref.itf, 4) << ",ok\n";
            else
                t1 << ",,,\"missing: " << r.missing << "\"\n";
        }
        md << "\n";
    }
}

const SystemResult* resultOf(const ClipOutcome& o, const std::string& sys) {
    const SystemResult* r = nullptr;
    for (const auto& x : o.results)
        if (x.system == sys) r = &x;
    return r;
}

bool hasDetection(const SystemResult& r) { return measured(r) && r.metrics->have_detection; }

void detectionTable(std::ostream& md, const ReportInput& in, const std::string& title, const std::string& sys,
                    Notes& notes) {
    md << "\n### " << title << "\n\n| clip | objects | GT boxes | detections | TP | FP | FN | DR | FAR | FP/frame | "
          "MOTA | MOTP | IDF1 | ID sw. |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (size_t ci = 0; ci < in.clips.size(); ++ci) {
        const std::string& clip = in.clips[ci].name;
        const SystemResult* r = resultOf(in.outcomes[ci], sys);
        md << "| " << clip << " |";
        if (!r) {
            md << " not run (not in --systems) |" << emptyCells(12) << "\n";
            continue;
        }
        if (hasDetection(*r)) {
            const DetectionSummary& d = r->metrics->detection;
            md << " " << d.gt_objects << " | " << d.gt_boxes << " | " << d.detections << " | " << d.tp << " | "
               << d.fp << " | " << d.fn << " | " << f2(d.dr, 3) << " | " << f2(d.far, 3) << " | "
               << f2(d.fp_per_frame, 2) << " | " << f2(d.mota, 3) << " | " << f2(d.motp, 3) << " | "
               << f2(d.idf1, 3) << " | " << d.switches << " |\n";
        } else {
            const std::string why = !r->ran ? r->missing : r->detection_missing;
            md << " missing |" << emptyCells(12) << "\n";
            if (r->ran) notes.add(clip + " / " + sys + " (detection)", why);
            else notes.add(clip + " / " + sys, why);
        }
    }
}

void detectionCsv(const ReportInput& in) {
    std::ofstream t23(in.out_dir + "/tables23_detection.csv");
    t23 << "clip,system,iou,gt_objects,gt_boxes,detections,ignored,tp,fp,fn,dr,far,fp_per_frame,mota,motp_iou,idf1,"
           "idp,idr,id_switches,status\n";
    for (size_t ci = 0; ci < in.clips.size(); ++ci)
        for (const SystemResult& r : in.outcomes[ci].results) {
            if (r.system != "aerostab" && r.system != "after") continue;
            t23 << in.clips[ci].name << "," << r.system << "," << in.iou << ",";
            if (hasDetection(r)) {
                const DetectionSummary& d = r.metrics->detection;
                t23 << d.gt_objects << "," << d.gt_boxes << "," << d.detections << "," << d.ignored << "," << d.tp
                    << "," << d.fp << "," << d.fn << "," << f2(d.dr, 5) << "," << f2(d.far, 5) << ","
                    << f2(d.fp_per_frame, 4) << "," << f2(d.mota, 5) << "," << f2(d.motp, 5) << ","
                    << f2(d.idf1, 5) << "," << f2(d.idp, 5) << "," << f2(d.idr, 5) << "," << d.switches << ",ok\n";
            } else {
                t23 << ",,,,,,,,,,,,,,,,\"missing: " << (!r.ran ? r.missing : r.detection_missing) << "\"\n";
            }
        }
}

void modernRow(std::ostream& md, std::ostream& mc, const SystemResult& r) {
    const VideoMetrics& m = *r.metrics;
    const bool orig = r.system == "original";
    md << " " << f2(m.itf_picture) << " | " << f2(100 * m.share_mean, 1) << "% / " << f2(100 * m.share_min, 1)
       << "% | " << (m.have_crop ? f2(m.crop.cropping, 3) + " (" + f2(m.crop.cropping_min, 3) + ")" : "-")
       << " | " << (m.have_crop ? f2(m.crop.zoom, 4) : "-") << " | " << (m.have_crop ? f2(m.crop.distortion, 4) : "-")
       << " | "
       << (m.have_stability ? f2(m.stability.score, 3) + " [" + f2(m.stability.x, 2) + " / " + f2(m.stability.y, 2) + "]"
                            : "-")
       << " | "
       << (m.have_shake ? f2(m.shake.rms, 3) + " [" + f2(m.shake.rms_x, 2) + " / " + f2(m.shake.rms_y, 2) + "]" +
                              (m.shake_mode == "still" ? "" : " (" + m.shake_mode + ")")
                        : "-")
       << " | " << (orig ? "-" : f2(r.fps, 1)) << " |\n";
    mc << m.frames << "," << f2(m.itf, 4) << "," << f2(m.itf_picture, 4) << "," << f2(m.share_mean, 5) << ","
       << f2(m.share_min, 5) << ",";
    if (m.have_crop)
        mc << f2(m.crop.cropping, 5) << "," << f2(m.crop.cropping_min, 5) << "," << f2(m.crop.distortion, 5) << ","
           << f2(m.crop.distortion_mean, 5) << ",";
    else
        mc << ",,,,";
    mc << f2(m.stability.score, 5) << "," << f2(m.stability.translation, 5) << "," << f2(m.stability.rotation, 5)
       << "," << f2(m.stability.x, 5) << "," << f2(m.stability.y, 5) << ",";
    if (m.have_shake)
        mc << m.shake_mode << "," << f2(m.shake.rms, 4) << "," << f2(m.shake.rms_x, 4) << "," << f2(m.shake.rms_y, 4)
           << "," << f2(m.shake.corner_rms, 4) << ",";
    else
        mc << ",,,,,";
    mc << (orig ? "" : f2(r.seconds, 3)) << "," << (orig ? "" : f2(r.fps, 2)) << ","
       << (m.have_crop ? f2(m.crop.zoom, 5) : "") << ",ok\n";
}

void modernTable(std::ostream& md, const ReportInput& in, Notes& notes) {
    md << "\n### Modern measures and speed\n\nreal picture = share of each frame that shows its own input frame "
          "(mean / min); CR = cropping ratio (mean, min), DV = distortion sigma2/sigma1 (worst frame); stability = "
          "(translation + rotation)/2 [x / y]; zoom = output scale / input scale (mean s_t of B_t); residual shake = RMS px of the view about its own 1 s low-pass "
          "(registered to the still; [x / y]); fps = frames / wall time of the run (decode + stabilize + x264 "
          "encode, 2 cores shared).\n\n"
          "| clip | system | ITF real-pic. | real picture | CR | zoom | DV | stability [x / y] | residual shake px [x / y] | fps |\n"
          "|---|---|---|---|---|---|---|---|---|---|\n";
    std::ofstream mc(in.out_dir + "/modern.csv");
    mc << "clip,system,frames,itf_db,itf_picture_db,picture_share_mean,picture_share_min,cropping_ratio,cropping_min,"
          "distortion_worst,distortion_mean,stability,stability_translation,stability_rotation,stability_x,stability_y,"
          "shake_mode,shake_px,shake_x_px,shake_y_px,shake_corner_rms_px,seconds,fps,zoom,status\n";
    for (size_t ci = 0; ci < in.clips.size(); ++ci)
        for (const SystemResult& r : in.outcomes[ci].results) {
            const std::string& clip = in.clips[ci].name;
            md << "| " << clip << " | " << r.system << " |";
            mc << clip << "," << r.system << ",";
            if (!measured(r)) {
                md << " missing |" << emptyCells(7) << "\n";
                mc << ",,,,,,,,,,,,,,,,,,,,,,\"missing: " << r.missing << "\"\n";
                notes.add(clip + " / " + r.system, r.missing);
                continue;
            }
            modernRow(md, mc, r);
        }
}

}  // namespace

std::string fixedOrNa(double v, int digits) {
    if (!std::isfinite(v)) return "n/a";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

void Notes::add(const std::string& who, const std::string& why) {
    for (const auto& n : notes_)
        if (n.first == who && n.second == why) return;
    notes_.emplace_back(who, why);
}

std::string writeReport(const ReportInput& in) {
    std::ostringstream md;
    Notes notes;
    std::vector<std::string> plots;
    if (!in.path_only) {
        table1(md, in, notes);
        detectionTable(md, in, "Table 2 - detection, integrated with stabilization (aerostab), IoU >= " + f2(in.iou, 2),
                       "aerostab", notes);
        detectionTable(md, in, "Table 3 - detection after stabilization (after), IoU >= " + f2(in.iou, 2), "after",
                       notes);
        detectionCsv(in);
    }
    modernTable(md, in, notes);
    md << writePathTables(in, notes);
    if (!in.path_only) plots = writePsnrPlots(in, notes);
    if (!notes.list().empty()) {
        md << "\nmissing:\n\n";
        for (const auto& n : notes.list()) md << "- " << n.first << ": " << n.second << "\n";
    }
    if (!plots.empty()) {
        md << "\nFig. 12 (per-frame PSNR):";
        for (const auto& p : plots) md << " " << p;
        md << "\n";
    }
    std::ofstream f(in.out_dir + "/tables.md");
    f << md.str();
    if (!f) throw InputError("cannot write '" + in.out_dir + "/tables.md'");
    return md.str();
}

}  // namespace aeroeval::cli
