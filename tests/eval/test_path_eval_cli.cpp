// The camera-path evaluation through the aeroeval CLI (issue 14): the
// large-mover scenes, the output-motion figure, plot-path, compare --variants.
#include "aeroeval_cli.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace {

using aeroeval_cli_test::CliResult;
using aeroeval_cli_test::jsonNumber;
using aeroeval_cli_test::samplePath;

class PathEvalCli : public aeroeval_cli_test::AeroevalCli {
protected:
    // A large-mover clip of 320x240, 32 frames (made once per scene).
    static std::string clip(const std::string& scene) {
        const std::string base = tmp(scene);
        struct stat st {};
        if (stat((base + ".mp4").c_str(), &st) != 0) {
            const CliResult r = run("synth --image '" + samplePath("aero1.jpg") + "' --scene " + scene + " -o '" + base +
                                    ".mp4' --gt-out '" + base + ".gt.txt' --path-out '" + base + ".path.csv' --world-out '" +
                                    base + ".world.png' --size 320x240 --frames 32 --preset ultrafast --quiet");
            EXPECT_EQ(r.code, 0) << r.err;
        }
        return base;
    }
};

bool exists(const std::string& p) {
    struct stat st {};
    return stat(p.c_str(), &st) == 0;
}

// Per frame (1-based), the box area of the GT file's rows.
std::vector<double> boxAreas(const std::string& gt, int frames) {
    std::vector<double> area(frames + 1, 0.0);
    std::istringstream in(read_text(gt));
    std::string line;
    while (std::getline(in, line)) {
        int f = 0, id = 0;
        double l, t, w, h;
        if (std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf,%lf", &f, &id, &l, &t, &w, &h) == 6 && f <= frames)
            area[f] += w * h;
    }
    return area;
}

// Per frame, {true h02, true h12, intended h02, intended h12}.
std::vector<std::vector<double>> pathShifts(const std::string& csv) {
    std::vector<std::vector<double>> rows;
    std::istringstream in(read_text(csv));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::vector<double> v;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) v.push_back(std::stod(c));
        rows.push_back({v[3], v[6], v[12], v[15]});
    }
    return rows;
}

const char* const kPathCsv =
    "# aerostab path v1 width=640 height=480 zoom=1.0213 smoother=gaussian\n"
    "frame,x,y,angle_deg,scale,x_smooth,y_smooth,angle_deg_smooth,scale_smooth,x_lo,x_hi,y_lo,y_hi,angle_deg_lo,"
    "angle_deg_hi,scale_lo,scale_hi\n"
    "0,0,0,0,1,0,0,0,1,-6,6,-5,5,-0.8,0.8,0.99,1.03\n"
    "1,2.1,-1.0,0.05,1.002,0.4,-0.2,0.01,1.0,-5.6,6.4,-5.2,4.8,-0.79,0.81,0.99,1.03\n"
    "2,-1.2,0.8,-0.03,0.998,0.8,-0.3,0.02,1.0,-5.2,6.8,-5.3,4.7,-0.78,0.82,0.99,1.03\n"
    "3,3.0,-0.4,0.07,1.001,1.2,-0.4,0.03,1.0,-4.8,7.2,-5.4,4.6,-0.77,0.83,0.99,inf\n";

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST_F(PathEvalCli, LargeMoverCoversFortyPercentOverAStaticCamera) {
    const std::string b = clip("large-mover");
    const std::vector<double> area = boxAreas(b + ".gt.txt", 32);
    double most = 0;
    for (double a : area) most = std::max(most, a);
    EXPECT_NEAR(most / (320 * 240), 0.40, 0.01);
    EXPECT_EQ(area[1], 0.0);  // enters after 10 % of the clip
    EXPECT_EQ(area[32], 0.0);  // gone by 90 %
    const auto p = pathShifts(b + ".path.csv");
    ASSERT_EQ(p.size(), 32u);
    for (const auto& r : p) {
        EXPECT_DOUBLE_EQ(r[0], p[0][0]);  // no shake, no pan
        EXPECT_DOUBLE_EQ(r[1], p[0][1]);
        EXPECT_DOUBLE_EQ(r[2], r[0]);
    }
    const cv::Mat world = cv::imread(b + ".world.png");
    EXPECT_EQ(world.size(), cv::Size(640, 480));
}

TEST_F(PathEvalCli, LargeMoverPanFollowsASteadyPanWithShake) {
    const std::string b = clip("large-mover-pan");
    const auto p = pathShifts(b + ".path.csv");
    ASSERT_EQ(p.size(), 32u);
    double shake = 0;
    for (size_t k = 1; k < p.size(); ++k) {
        EXPECT_NEAR(p[k][2] - p[k - 1][2], -1.5, 1e-9);  // intended: 1.5 px/frame to the right
        EXPECT_NEAR(p[k][3], p[0][3], 1e-9);
        shake = std::max(shake, std::abs(p[k][0] - p[k][2]));
    }
    EXPECT_GT(shake, 1.0);  // the true camera shakes about it
    double most = 0;
    for (double a : boxAreas(b + ".gt.txt", 32)) most = std::max(most, a);
    EXPECT_NEAR(most / (320 * 240), 0.40, 0.02);
}

TEST_F(PathEvalCli, OutputMotionIsZeroForTheInputAndMeasuresAKnownDrift) {
    const std::string b = clip("large-mover");
    const std::string common = " --original '" + b + ".mp4' --gt-path '" + b + ".path.csv' --json - "
                               "--threads 2 --sift-features 400";
    CliResult r = run("metrics '" + b + ".mp4'" + common);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(jsonNumber(r.out, "motion_static_camera"), 1);
    EXPECT_NEAR(jsonNumber(r.out, "drift_centre_px"), 0.0, 0.05);
    EXPECT_NEAR(jsonNumber(r.out, "drift_corners_px"), 0.0, 0.05);
    // An output drifting 0.5 px/frame to the left (whole-pixel crop steps, at
    // most 20 px) and scaled by 320/300: |w_k| = min(floor(0.5 k), 20) * 320/300.
    const std::string drift = tmp("drift.mp4");
    ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -y -i '" + b + ".mp4' -vf \"crop=300:225:'floor(n*0.5)':8:exact=1,"
                           "scale=320:240:flags=bicubic\" -c:v libx264 -preset ultrafast -crf 12 '" + drift + "'")
                              .c_str()),
              0);
    r = run("metrics '" + drift + "'" + common);
    ASSERT_EQ(r.code, 0) << r.err;
    double expect = 0;
    for (int k = 0; k < 32; ++k) expect += std::min(k / 2, 20) * (320.0 / 300.0) / 32;
    EXPECT_NEAR(jsonNumber(r.out, "drift_centre_px"), expect, 0.1 * expect);
    EXPECT_NEAR(jsonNumber(r.out, "zoom"), 320.0 / 300.0, 0.005);
}

TEST_F(PathEvalCli, PlotPathWritesAPictureThatDecodes) {
    const std::string csv = tmp("path.csv"), png = tmp("path.png");
    writeText(csv, kPathCsv);
    const CliResult r = run("plot-path '" + csv + "' -o '" + png + "' --title 'gaussian, smoothing 15' --size 800x900");
    ASSERT_EQ(r.code, 0) << r.err;
    const cv::Mat img = cv::imread(png);
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.size(), cv::Size(800, 900));
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd);
    EXPECT_GT(sd[0], 10.0);  // not blank
}

TEST_F(PathEvalCli, PlotPathRejectsABadCsvAndSaysWhenGnuplotIsMissing) {
    const std::string bad = tmp("bad.csv"), png = tmp("bad.png");
    writeText(bad, std::string(kPathCsv) + "4,1,2,oops,1,1,1,1,1,0,0,0,0,0,0,0,0\n");
    CliResult r = run("plot-path '" + bad + "' -o '" + png + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("line 7: 'oops' is not a number"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(png));
    writeText(bad, "frame,x,y\n0,1,2\n");
    r = run("plot-path '" + bad + "' -o '" + png + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("no column 'x_smooth'"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(png));
    const std::string good = tmp("good.csv"), empty_dir = tmp("no_tools");
    writeText(good, kPathCsv);
    ASSERT_EQ(std::system(("mkdir -p '" + empty_dir + "'").c_str()), 0);
    r = run("plot-path '" + good + "' -o '" + png + "'", "PATH='" + empty_dir + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(png));
    EXPECT_EQ(run("plot-path '" + good + "'").code, 2);  // no -o
}

// compare --variants with a stand-in aerohost that copies IN to OUT and
// fails, as aerohost does on an unknown value, for smoother=l1.
TEST_F(PathEvalCli, CompareRunsVariantsWithVidstabsZoomAndReportsFailedOnes) {
    const std::string b = clip("large-mover");
    const std::string host = tmp("fake_aerohost.sh"), plugin = tmp("fake.so"), args = tmp("fake_args.txt");
    writeText(plugin, "");
    writeText(host, "#!/bin/sh\n"
                    "for a; do [ \"$a\" = smoother=l1 ] && { echo \"unknown value 'l1' for smoother\" >&2; exit 2; }; done\n"
                    "echo \"$@\" >> '" + args + "'\n"
                    "in=$3; out=; prev=; for a; do [ \"$prev\" = -o ] && out=$a; prev=$a; done\n"
                    "cp \"$in\" \"$out\"\n");
    ASSERT_EQ(std::system(("chmod +x '" + host + "'").c_str()), 0);
    const std::string out = tmp("cmp_variants");
    const CliResult r = run("compare --out '" + out + "' --clips '" + b + ".mp4' --systems original,vidstab "
                            "--variants 'vz=-p zoom={vidstab_zoom} -p smoothing=20;l1=-p smoother=l1' --aerohost '" +
                            host + "' --plugin '" + plugin + "' --measures shake --threads 2 --sift-features 300 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string md = read_text(out + "/path_tables.md");
    EXPECT_NE(md.find("#### large-mover (static camera"), std::string::npos) << md;
    EXPECT_NE(md.find("| aerostab:vz | "), std::string::npos) << md;
    EXPECT_NE(md.find("| aerostab:l1 | missing |"), std::string::npos) << md;
    EXPECT_NE(read_text(out + "/tables.md").find("unknown value 'l1' for smoother"), std::string::npos);
    EXPECT_EQ(read_text(out + "/tables.md").find("Table 1"), std::string::npos);  // --measures shake
    // The variant ran with vid.stab's zoom on this clip, as a number.
    const std::string a = read_text(args);
    const size_t z = a.find("zoom=");
    ASSERT_NE(z, std::string::npos) << a;
    const double zoom = std::strtod(a.c_str() + z + 5, nullptr);
    EXPECT_GE(zoom, 1.0);
    EXPECT_LT(zoom, 1.5);
    EXPECT_NE(a.find("smoothing=20"), std::string::npos);
    // The copy is the input: zoom 1, no output motion.
    const std::string csv = read_text(out + "/path_tables.csv");
    const size_t row = csv.find("large-mover,aerostab:vz,");
    ASSERT_NE(row, std::string::npos) << csv;
    EXPECT_NE(csv.find(",1.0000,", row), std::string::npos) << csv.substr(row, 120);
    EXPECT_TRUE(exists(out + "/large-mover/aerostab_vz.mp4"));
}

TEST_F(PathEvalCli, CompareVariantsUsageErrors) {
    // Checked before any clip is looked at.
    const std::string c = " --out '" + tmp("cv") + "' --clips '" + tmp("none.mp4") + "'";
    EXPECT_EQ(run("compare" + c + " --variants 'novalue'").code, 2);
    EXPECT_EQ(run("compare" + c + " --variants 'a=-p x=1;a=-p x=2'").code, 2);
    EXPECT_EQ(run("compare" + c + " --systems original --variants 'z=-p zoom={vidstab_zoom}'").code, 2);
    EXPECT_EQ(run("compare" + c + " --measures fast").code, 2);
}
