// The aeroeval CLI end to end: synth -> H.264 file -> shake, and (d) bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "file_text.hpp"

#include "aeroeval_cli.hpp"

namespace {

using aeroeval_cli_test::CliResult;
using aeroeval_cli_test::jsonNumber;
using aeroeval_cli_test::samplePath;

class Cli : public aeroeval_cli_test::AeroevalCli {
protected:
    // A small synthetic clip, made once: 320x240, 60 frames.
    static const std::string& clip() {
        static std::string path;
        if (path.empty()) {
            const std::string p = tmp("clip.mp4");
            const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + p + "' --path-out '" +
                              tmp("clip.csv") + "' --size 320x240 --frames 60 --seed 5 --quiet");
            EXPECT_EQ(r.code, 0) << r.err;
            path = p;
        }
        return path;
    }
};

void writeTextFile(const std::string& path) {
    std::ofstream f(path);
    f << "this is not a video, nor an image\n";
}

}  // namespace

TEST_F(Cli, HelpAndUsageErrors) {
    EXPECT_EQ(run("--help").code, 0);
    EXPECT_EQ(run("").code, 2);
    const CliResult a = run("frobnicate");
    EXPECT_EQ(a.code, 2);
    EXPECT_NE(a.err.find("unknown command"), std::string::npos);
    const CliResult b = run("shake --bogus x.mp4");
    EXPECT_EQ(b.code, 2);
    EXPECT_NE(b.err.find("unknown option --bogus"), std::string::npos);
    const CliResult c = run("synth -o x.mp4");
    EXPECT_EQ(c.code, 2);
    EXPECT_NE(c.err.find("--image is required"), std::string::npos);
}

TEST_F(Cli, SynthWritesVideoAndDeterministicPath) {
    ASSERT_EQ(clip(), tmp("clip.mp4"));
    struct stat st {};
    ASSERT_EQ(stat(clip().c_str(), &st), 0);
    EXPECT_GT(st.st_size, 10000);
    const std::string csv = read_text(tmp("clip.csv"));
    EXPECT_EQ(csv.rfind("frame,true_h00,", 0), 0u);
    int lines = 0;
    for (char ch : csv) lines += ch == '\n';
    EXPECT_EQ(lines, 61);
    const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + tmp("clip2.mp4") + "' --path-out '" +
                      tmp("clip2.csv") + "' --size 320x240 --frames 60 --seed 5 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(read_text(tmp("clip2.csv")), csv);
}

TEST_F(Cli, ShakeStillModeOnEncodedClipMatchesTruth) {
    const CliResult r = run("shake '" + clip() + "' --image '" + samplePath("aero1.jpg") + "' --truth '" + tmp("clip.csv") +
                      "' --json - --csv '" + tmp("pf.csv") + "' --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("mode = STILL"), std::string::npos) << r.err;  // human summary on stderr with --json -
    EXPECT_NE(r.out.find("\"mode\": \"still\""), std::string::npos) << r.out;
    EXPECT_EQ(jsonNumber(r.out, "frames"), 60);
    EXPECT_EQ(jsonNumber(r.out, "failed"), 0);
    EXPECT_EQ(jsonNumber(r.out, "scored"), 30);
    const double shake = jsonNumber(r.out, "shake_px"), truth = jsonNumber(r.out, "truth_shake_px");
    EXPECT_GT(truth, 1.0);
    // H.264 (crf 20) and noise: still within 3% of the planted figure.
    EXPECT_NEAR(shake, truth, 0.03 * truth);
    EXPECT_LT(jsonNumber(r.out, "truth_corner_err_mean_px"), 0.1);
    int lines = 0;
    for (char ch : read_text(tmp("pf.csv"))) lines += ch == '\n';
    EXPECT_EQ(lines, 61);
}

TEST_F(Cli, ShakeFrameToFrameModeSaysSoAndAgrees) {
    const CliResult r = run("shake '" + clip() + "' --truth '" + tmp("clip.csv") + "' --json -");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("mode = FRAME-TO-FRAME"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("\"mode\": \"frame-to-frame\""), std::string::npos);
    const double shake = jsonNumber(r.out, "shake_px"), truth = jsonNumber(r.out, "truth_shake_px");
    EXPECT_NEAR(shake, truth, 0.05 * truth);
}

// The homography variant of the frame-to-frame mode reads the planted shake
// of a flat scene too, and says which motion it accumulated.
TEST_F(Cli, ShakeFrameToFrameHomographyAgrees) {
    const CliResult r = run("shake '" + clip() + "' --truth '" + tmp("clip.csv") + "' --motion homography --json -");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("consecutive-frame homographies"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("\"motion\": \"homography\""), std::string::npos) << r.out;
    const double shake = jsonNumber(r.out, "shake_px"), truth = jsonNumber(r.out, "truth_shake_px");
    EXPECT_NEAR(shake, truth, 0.05 * truth);
    const CliResult bad = run("shake '" + clip() + "' --motion affine");
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--motion must be similarity or homography"), std::string::npos) << bad.err;
    const CliResult still = run("shake '" + clip() + "' --image x.jpg --motion homography");
    EXPECT_EQ(still.code, 2);
    EXPECT_NE(still.err.find("frame-to-frame mode"), std::string::npos) << still.err;
}

// (d) Bad input: non-zero exit and a message naming the problem.
TEST_F(Cli, MissingVideoFails) {
    const CliResult r = run("shake '" + tmp("nope.mp4") + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST_F(Cli, NonVideoFileFails) {
    writeTextFile(tmp("notes.mp4"));
    const CliResult r = run("shake '" + tmp("notes.mp4") + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("cannot read video"), std::string::npos) << r.err;
    const CliResult s = run("shake '" + samplePath("aero1.jpg") + "'");
    EXPECT_EQ(s.code, 1);
    EXPECT_FALSE(s.err.empty());
}

TEST_F(Cli, MissingOrUndecodableStillFails) {
    const CliResult a = run("shake '" + clip() + "' --image '" + tmp("nope.jpg") + "'");
    EXPECT_EQ(a.code, 1);
    EXPECT_NE(a.err.find("does not exist"), std::string::npos) << a.err;
    writeTextFile(tmp("notes.jpg"));
    const CliResult b = run("shake '" + clip() + "' --image '" + tmp("notes.jpg") + "'");
    EXPECT_EQ(b.code, 1);
    EXPECT_NE(b.err.find("cannot decode still image"), std::string::npos) << b.err;
    const CliResult c = run("synth --image '" + tmp("nope.jpg") + "' -o '" + tmp("x.mp4") + "'");
    EXPECT_EQ(c.code, 1);
}

TEST_F(Cli, StillThatDoesNotRegisterFails) {
    // A still of another scene: a synthetic checkerboard-and-noise image.
    const std::string other = tmp("other.ppm");
    {
        std::ofstream f(other, std::ios::binary);
        const int w = 400, h = 300;
        f << "P6\n" << w << " " << h << "\n255\n";
        unsigned s = 12345;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                s = s * 1103515245u + 12345u;
                const unsigned char v = ((x / 23 + y / 17) % 2 ? 200 : 40) + ((s >> 16) % 40);
                f.put(char(v)).put(char(v)).put(char(255 - v));
            }
    }
    const CliResult r = run("shake '" + clip() + "' --image '" + other + "'");
    EXPECT_EQ(r.code, 3) << r.out << r.err;
    EXPECT_NE(r.err.find("does not register"), std::string::npos) << r.err;
}

TEST_F(Cli, SynthWritesMotGroundTruthOfMoversAndParked) {
    const std::string gt = tmp("movers_gt.txt"), parked = tmp("movers_parked.txt");
    const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + tmp("movers.mp4") +
                            "' --size 320x240 --frames 30 --seed 2 --vehicles 5 --people 3 --parked 2 --gt-out '" + gt +
                            "' --parked-out '" + parked + "' --preset ultrafast");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("5 moving vehicles, 0 large vehicles, 3 people, 2 parked"), std::string::npos) << r.out;
    std::istringstream in(read_text(gt));
    std::string line;
    int rows = 0, cars = 0, people = 0;
    while (std::getline(in, line)) {
        int frame = 0, id = 0, consider = -1, cls = 0;
        double l, t, w, h, vis;
        ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf,%lf,%d,%d,%lf", &frame, &id, &l, &t, &w, &h, &consider,
                              &cls, &vis),
                  9)
            << line;
        EXPECT_GE(frame, 1);
        EXPECT_LE(frame, 30);
        EXPECT_GE(id, 1);
        EXPECT_LE(id, 8);  // parked ids (9, 10) are not in the movers' file
        EXPECT_TRUE(consider == 0 || consider == 1);
        EXPECT_TRUE(cls == 3 || cls == 1) << line;
        cars += cls == 3;
        people += cls == 1;
        ++rows;
    }
    EXPECT_GT(cars, 30);
    EXPECT_GT(people, 15);
    EXPECT_LE(rows, 8 * 30);
    const std::string p = read_text(parked);
    EXPECT_FALSE(p.empty());
    EXPECT_NE(p.find(",9,"), std::string::npos);
}

// ---- aeroeval metrics / videostab / compare

namespace {

std::vector<double> csvColumn(const std::string& csv, int col) {
    std::vector<double> v;
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string cell;
        for (int c = 0; c <= col && std::getline(ls, cell, ','); ++c)
            if (c == col) v.push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
    }
    return v;
}

}  // namespace

// A 30-frame 320x240 clip with movers, its path and ground truth, made once
// (sidecar names as `compare` looks for them).
static const std::string& shortClip(CliResult (*run)(const std::string&, const std::string&), const std::string& dir) {
    static std::string path;
    if (path.empty()) {
        const std::string p = dir + "/short.mp4";
        const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + p + "' --path-out '" + dir +
                                "/short.path.csv' --gt-out '" + dir + "/short.gt.txt' --size 320x240 --frames 30 "
                                "--seed 8 --vehicles 4 --people 2 --preset ultrafast --quiet", "");
        EXPECT_EQ(r.code, 0) << r.err;
        path = p;
    }
    return path;
}

// A scene with depth: ground truth of movers and structure, the ground-plane
// path, and metrics counting false tracks (one on a building) with --structure.
TEST_F(Cli, SynthSceneWithDepthAndFalseTracksOnStructure) {
    const std::string b = tmp("depth");
    const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + b + ".mp4' --scene orbit "
                            "--size 192x144 --frames 12 --seed 4 --gt-out '" + b + ".gt.txt' --structure-out '" + b +
                            ".structure.txt' --path-out '" + b + ".path.csv' --preset ultrafast");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("ms/frame"), std::string::npos) << r.out;
    auto rows = [](const std::string& text) {
        std::vector<std::vector<double>> out;
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line)) {
            std::vector<double> v(9);
            if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4],
                            &v[5], &v[6], &v[7], &v[8]) == 9)
                out.push_back(v);
        }
        return out;
    };
    const auto gt = rows(read_text(b + ".gt.txt")), st = rows(read_text(b + ".structure.txt"));
    ASSERT_FALSE(gt.empty());
    ASSERT_FALSE(st.empty());
    for (const auto& v : gt) EXPECT_TRUE(v[7] == 1 || v[7] == 3);
    for (const auto& v : st) EXPECT_TRUE(v[7] >= 20 && v[7] <= 22);
    EXPECT_EQ(csvColumn(read_text(b + ".path.csv"), 0).size(), 12u);
    // Tracks: the GT itself, plus one false track on the largest building box of every frame.
    std::ofstream t(b + ".tracks.txt");
    for (const auto& v : gt) t << int(v[0]) << "," << int(v[1]) << "," << v[2] << "," << v[3] << "," << v[4] << "," << v[5] << ",1,-1,-1,-1\n";
    for (int f = 1; f <= 12; ++f) {
        const std::vector<double>* best = nullptr;
        for (const auto& v : st)
            if (int(v[0]) == f && v[7] == 20 && (!best || v[4] * v[5] > (*best)[4] * (*best)[5])) best = &v;
        ASSERT_NE(best, nullptr);
        const auto& v = *best;
        t << f << ",999," << v[2] + 0.25 * v[4] << "," << v[3] + 0.25 * v[5] << "," << 0.5 * v[4] << "," << 0.5 * v[5] << ",1,-1,-1,-1\n";
    }
    t.close();
    const CliResult m = run("metrics '" + b + ".mp4' --tracks '" + b + ".tracks.txt' --gt '" + b + ".gt.txt' --structure '" +
                            b + ".structure.txt' --no-shake --sift-features 100 --json -");
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_EQ(jsonNumber(m.out, "false_tracks"), 1) << m.out;
    EXPECT_EQ(jsonNumber(m.out, "false_tracks_structure"), 1) << m.out;
    EXPECT_NEAR(jsonNumber(m.out, "false_tracks_per_100_frames"), 100.0 / 12, 1e-4) << m.out;
    EXPECT_EQ(run("metrics '" + b + ".mp4' --structure '" + b + ".structure.txt'").code, 2);
}

// (PSNR) per-frame PSNR equals ffmpeg's psnr filter on the same frame pairs
// (the Y plane; ffmpeg's metadata printed with 6 decimals).
TEST_F(Cli, MetricsPsnrAgreesWithFfmpeg) {
    const std::string v = shortClip(run, dir_);
    const std::string log = tmp("ffpsnr.txt");
    const std::string cmd = "ffmpeg -nostdin -v error -i '" + v + "' -i '" + v +
                            "' -filter_complex \"[0]trim=end_frame=29,setpts=PTS-STARTPTS[a];[1]trim=start_frame=1,"
                            "setpts=PTS-STARTPTS[b];[a][b]psnr,metadata=print:key=lavfi.psnr.psnr.y:file=" +
                            log + "\" -f null - 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::vector<double> ff;
    std::istringstream in(read_text(log));
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("lavfi.psnr.psnr.y=", 0) == 0) ff.push_back(std::strtod(line.c_str() + 18, nullptr));
    ASSERT_EQ(ff.size(), 29u);
    const CliResult r = run("metrics '" + v + "' --no-shake --quiet --csv '" + tmp("m.csv") + "' --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto ours = csvColumn(read_text(tmp("m.csv")), 1);
    ASSERT_EQ(ours.size(), 30u);  // 30 frames, the last has no pair
    for (int k = 0; k < 29; ++k) EXPECT_NEAR(ours[k], ff[k], 0.01) << "pair " << k + 1;
    EXPECT_TRUE(std::isnan(ours[29]));
}

// (identity) A stabilizer whose output is its input: every measure that does
// not depend on the stabilizer equals the input's, and cropping/distortion
// are those of the identity.
TEST_F(Cli, MetricsOfOutputEqualToInputGiveTheInputsFigures) {
    const std::string v = shortClip(run, dir_);
    const std::string copy = tmp("copy_of_short.mp4");
    ASSERT_EQ(std::system(("cp '" + v + "' '" + copy + "'").c_str()), 0);
    const CliResult r = run("metrics '" + copy + "' --original '" + v + "' --gt-path '" + dir_ +
                            "/short.path.csv' --window 9 --json - --threads 2 --sift-features 500 --tracks '" + dir_ +
                            "/short.gt.txt' --gt '" + dir_ + "/short.gt.txt' --tracks-frame output");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string& j = r.out;
    for (const char* key : {"itf_db", "itf_picture_db", "picture_share_mean", "picture_share_min", "stability",
                            "stability_x", "stability_y", "stability_rotation"})
        EXPECT_DOUBLE_EQ(jsonNumber(j, key), jsonNumber(j, std::string("original_") + key)) << key;
    EXPECT_DOUBLE_EQ(jsonNumber(j, "picture_share_mean"), 1.0);
    EXPECT_EQ(jsonNumber(j, "itf_gain_db"), 0.0);
    EXPECT_NEAR(jsonNumber(j, "cropping_ratio"), 1.0, 1e-3);
    EXPECT_NEAR(jsonNumber(j, "distortion"), 1.0, 1e-3);
    // Residual shake through the true path and B_t (SIFT: ~0.01 px).
    EXPECT_NE(j.find("\"shake_mode\": \"truth+B\""), std::string::npos) << j;
    EXPECT_NEAR(jsonNumber(j, "shake_px"), jsonNumber(j, "original_shake_px"), 0.02);
    EXPECT_NEAR(jsonNumber(j, "original_shake_px"), jsonNumber(j, "true_shake_px"), 1e-9);
    // The ground truth as tracks, given in the output's frames (mapped back by
    // B_t^-1 ~ identity): a perfect detector and tracker.
    EXPECT_GT(jsonNumber(j, "gt_boxes"), 100);
    EXPECT_EQ(jsonNumber(j, "dr"), 1.0);
    EXPECT_EQ(jsonNumber(j, "far"), 0.0);
    EXPECT_EQ(jsonNumber(j, "mota"), 1.0);
    EXPECT_EQ(jsonNumber(j, "idf1"), 1.0);
    EXPECT_GT(jsonNumber(j, "motp_iou"), 0.99);
}

TEST_F(Cli, MetricsBadInput) {
    const std::string v = shortClip(run, dir_);
    const CliResult a = run("metrics '" + tmp("nope.mp4") + "'");
    EXPECT_EQ(a.code, 1);
    EXPECT_NE(a.err.find("does not exist"), std::string::npos) << a.err;
    writeTextFile(tmp("text.mp4"));
    const CliResult b = run("metrics '" + tmp("text.mp4") + "'");
    EXPECT_EQ(b.code, 1);
    EXPECT_NE(b.err.find("cannot read video"), std::string::npos) << b.err;
    // A ground-truth file with a broken line: named, before any video work.
    {
        std::ofstream f(tmp("broken_gt.txt"));
        f << "1,1,10,10,5,5,1,3,1\n2,1,11,10,5,5,1,3,1\n3,1,12,ten,5,5,1,3,1\n";
    }
    const CliResult c = run("metrics '" + v + "' --tracks '" + tmp("broken_gt.txt") + "' --gt '" + tmp("broken_gt.txt") + "'");
    EXPECT_EQ(c.code, 1);
    EXPECT_NE(c.err.find("broken_gt.txt: line 3"), std::string::npos) << c.err;
    // Tracks beyond the clip's frames.
    {
        std::ofstream f(tmp("late_tracks.txt"));
        f << "31,1,10,10,5,5,1,-1,-1,-1\n";
    }
    const CliResult d = run("metrics '" + v + "' --no-shake --tracks '" + tmp("late_tracks.txt") + "' --gt '" + dir_ +
                            "/short.gt.txt'");
    EXPECT_EQ(d.code, 1);
    EXPECT_NE(d.err.find("frame 31 is outside the sequence (1..30)"), std::string::npos) << d.err;
    // Mismatched frame counts: output vs original, and vs the ground-truth path.
    const std::string other = tmp("twenty.mp4");
    ASSERT_EQ(run("synth --image '" + samplePath("aero1.jpg") + "' -o '" + other + "' --path-out '" + tmp("twenty.csv") +
                  "' --size 320x240 --frames 20 --preset ultrafast --quiet")
                  .code,
              0);
    const CliResult e = run("metrics '" + other + "' --original '" + v + "' --no-shake");
    EXPECT_EQ(e.code, 1);
    EXPECT_NE(e.err.find("mismatched frame counts"), std::string::npos) << e.err;
    const CliResult f = run("metrics '" + v + "' --gt-path '" + tmp("twenty.csv") + "'");
    EXPECT_EQ(f.code, 1);
    EXPECT_NE(f.err.find("mismatched frame counts: the ground-truth path has 20 frames"), std::string::npos) << f.err;
    const CliResult g = run("metrics '" + v + "' --tracks x.txt");
    EXPECT_EQ(g.code, 2);
}

TEST_F(Cli, VideostabKeepsFramesAndSize) {
    const std::string v = shortClip(run, dir_);
    const CliResult r = run("videostab '" + v + "' '" + tmp("cv.mp4") + "' --preset ultrafast --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string probe = tmp("probe.txt");
    ASSERT_EQ(std::system(("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                           "stream=width,height,nb_read_frames -of csv=p=0 '" + tmp("cv.mp4") + "' >'" + probe + "'")
                              .c_str()),
              0);
    EXPECT_EQ(read_text(probe), "320,240,30\n");
    EXPECT_EQ(run("videostab '" + tmp("nope.mp4") + "' '" + tmp("cv2.mp4") + "'").code, 1);
}

// compare end to end on one short clip with cheap systems: tables, CSV, the
// plot, and systems that cannot run reported as missing with the reason.
TEST_F(Cli, CompareWritesTablesAndReportsMissingSystems) {
    const std::string v = shortClip(run, dir_);
    const std::string out = tmp("cmp");
    const CliResult r = run("compare --out '" + out + "' --clips '" + v + "' --systems original,deshake,after "
                            "--threads 2 --sift-features 500 --aerohost '" + tmp("no_aerohost") + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("deshake (2/3): running"), std::string::npos) << r.err;  // progress line
    const std::string md = read_text(out + "/tables.md");
    EXPECT_EQ(md, r.out);
    EXPECT_NE(md.find("### Table 1"), std::string::npos);
    EXPECT_NE(md.find("| short | "), std::string::npos);
    EXPECT_NE(md.find("short / after: aerohost not found at"), std::string::npos) << md;
    EXPECT_NE(md.find("Table 2 - detection"), std::string::npos);
    EXPECT_NE(md.find("not run (not in --systems)"), std::string::npos);  // aerostab not asked for
    const std::string t1 = read_text(out + "/table1_itf.csv");
    EXPECT_NE(t1.find("short,original,"), std::string::npos) << t1;
    EXPECT_NE(t1.find("short,deshake,"), std::string::npos) << t1;
    EXPECT_NE(t1.find("short,after,,,,\"missing: "), std::string::npos) << t1;
    EXPECT_NE(read_text(out + "/modern.csv").find("short,deshake,30,"), std::string::npos);
    struct stat st {};
    if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
        ASSERT_EQ(stat((out + "/short.psnr.png").c_str(), &st), 0);
        EXPECT_GT(st.st_size, 1000);
    }
    EXPECT_EQ(run("compare --out '" + out + "' --clips '" + tmp("nope.mp4") + "'").code, 1);
    EXPECT_EQ(run("compare --out '" + out + "' --clips '" + v + "' --systems bogus").code, 2);
}
