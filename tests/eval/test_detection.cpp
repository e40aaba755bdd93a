// Detection and tracking scores: the Hungarian solver (core's, as the
// scores use it: NaN forbids a pair), a hand-worked
// fixture, and a fixture whose MOTA/MOTP/IDF1 were computed once with
// py-motmetrics 1.4.0 (numpy 1.26, pandas, scipy; the numbers are kept here,
// no Python at test time).
#include "aeroeval/detection.hpp"
#include "aeroeval/mot.hpp"

#include "aerostab/assignment.hpp"
#include "aerostab/box_geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <numeric>
#include <sstream>

using namespace aeroeval;

namespace {

std::vector<MotRow> parse(const std::string& text, MotKind kind) {
    std::istringstream in(text);
    return readMot(in, kind, "fixture");
}

// Brute force over all injective partial assignments: the best number of
// pairs through allowed entries, then the least cost.
std::pair<int, double> bruteForce(const std::vector<std::vector<double>>& c) {
    const int r = int(c.size()), k = int(c[0].size());
    std::pair<int, double> best{-1, 0};
    std::vector<int> assign(r, -1);
    std::vector<char> used(k, 0);
    std::function<void(int, int, double)> rec = [&](int i, int n, double cost) {
        if (i == r) {
            if (n > best.first || (n == best.first && cost < best.second - 1e-12)) best = {n, cost};
            return;
        }
        rec(i + 1, n, cost);
        for (int j = 0; j < k; ++j)
            if (!used[j] && std::isfinite(c[i][j])) {
                used[j] = 1;
                rec(i + 1, n + 1, cost + c[i][j]);
                used[j] = 0;
            }
    };
    rec(0, 0, 0.0);
    return best;
}

}  // namespace

TEST(Hungarian, CoreAssignmentMatchesBruteForceOnRandomMatrices) {
    unsigned s = 7;
    auto rnd = [&] {
        s = s * 1103515245u + 12345u;
        return double((s >> 8) % 10000) / 10000.0;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int trial = 0; trial < 200; ++trial) {
        const int r = 1 + trial % 5, k = 1 + (trial / 5) % 5;
        std::vector<std::vector<double>> c(r, std::vector<double>(k));
        for (auto& row : c)
            for (double& v : row) v = rnd() < 0.35 ? nan : rnd();
        std::vector<double> flat;
        for (const auto& row : c) flat.insert(flat.end(), row.begin(), row.end());
        const std::vector<int> col_of = aerostab::solve_assignment(flat, r, k);
        ASSERT_EQ(int(col_of.size()), r);
        std::vector<std::pair<int, int>> pairs;
        for (int i = 0; i < r; ++i)
            if (col_of[i] >= 0) pairs.emplace_back(i, col_of[i]);
        double cost = 0;
        std::vector<char> ru(r, 0), cu(k, 0);
        for (auto [i, j] : pairs) {
            ASSERT_LT(j, k);
            ASSERT_TRUE(std::isfinite(c[i][j]));
            ASSERT_FALSE(ru[i] || cu[j]);
            ru[i] = cu[j] = 1;
            cost += c[i][j];
        }
        const auto bf = bruteForce(c);
        EXPECT_EQ(int(pairs.size()), bf.first) << "trial " << trial;
        EXPECT_NEAR(cost, bf.second, 1e-9) << "trial " << trial;
    }
}

TEST(Detection, BoxIou) {
    EXPECT_DOUBLE_EQ(aerostab::box_iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
    EXPECT_DOUBLE_EQ(aerostab::box_iou({0, 0, 10, 10}, {1, 0, 10, 10}), 90.0 / 110.0);
    EXPECT_DOUBLE_EQ(aerostab::box_iou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);
    EXPECT_DOUBLE_EQ(aerostab::box_iou({20, 0, 10, 10}, {20, 5, 10, 10}), 50.0 / 150.0);
}

// Worked by hand (see the comments): 3 frames, objects A (id 1, frames 1-3)
// and B (id 2, frames 1-2), one ignore box (consider = 0) in frame 3.
//   frame 1: A matched by track 1 (IoU 90/110), B missed, track 3 a false alarm
//   frame 2: A matched exactly by track 1; B by track 2 at IoU 50/150 = 1/3
//            (a match at tau 0.2, not at 0.5)
//   frame 3: A matched exactly by track 7 (an ID switch: A was track 1);
//            track 4 sits on the ignore box (dropped); track 5 a false alarm
const char* const kHandGt =
    "1,1,0,0,10,10,1,3,1\n"
    "1,2,20,0,10,10,1,3,1\n"
    "2,1,2,0,10,10,1,3,1\n"
    "2,2,22,0,10,10,1,3,1\n"
    "3,1,4,0,10,10,1,3,1\n"
    "3,9,40,40,10,10,0,3,1\n";
const char* const kHandTracks =
    "1,1,1,0,10,10,1,-1,-1,-1\n"
    "1,3,50,50,5,5,1,-1,-1,-1\n"
    "2,1,2,0,10,10,1,-1,-1,-1\n"
    "2,2,22,5,10,10,1,-1,-1,-1\n"
    "3,7,4,0,10,10,1,-1,-1,-1\n"
    "3,4,40,40,10,10,1,-1,-1,-1\n"
    "3,5,60,0,10,10,1,-1,-1,-1\n";

TEST(Detection, HandWorkedFixtureAtIou02) {
    const auto s = evaluateDetections(parse(kHandGt, MotKind::GroundTruth), parse(kHandTracks, MotKind::Results), 3, 0.2);
    EXPECT_EQ(s.gt_objects, 2);
    EXPECT_EQ(s.gt_boxes, 5);
    EXPECT_EQ(s.detections, 6);  // 7 rows, one dropped on the ignore box
    EXPECT_EQ(s.ignored, 1);
    EXPECT_EQ(s.tp, 4);  // f1: 1, f2: 2, f3: 1
    EXPECT_EQ(s.fp, 2);  // f1: track 3, f3: track 5
    EXPECT_EQ(s.fn, 1);  // f1: B
    EXPECT_DOUBLE_EQ(s.dr, 4.0 / 5.0);
    EXPECT_DOUBLE_EQ(s.far, 2.0 / 6.0);
    EXPECT_DOUBLE_EQ(s.fp_per_frame, 2.0 / 3.0);
    EXPECT_EQ(s.switches, 1);
    // MOTA = 1 - (FN + FP + IDSW) / GT = 1 - (1 + 2 + 1) / 5
    EXPECT_DOUBLE_EQ(s.mota, 0.2);
    // MOTP = mean IoU of the 4 matches: (90/110 + 1 + 1/3 + 1) / 4
    EXPECT_NEAR(s.motp, (90.0 / 110.0 + 1.0 + 1.0 / 3.0 + 1.0) / 4.0, 1e-12);
    // IDF1: A<->track 1 (2 frames), B<->track 2 (1 frame): IDTP 3, 2*3 / (5 + 6)
    EXPECT_EQ(s.idtp, 3);
    EXPECT_DOUBLE_EQ(s.idf1, 6.0 / 11.0);
    ASSERT_EQ(s.per_frame.size(), 3u);
    EXPECT_EQ(s.per_frame[2].ignored, 1);
    EXPECT_EQ(s.per_frame[2].fp, 1);
}

TEST(Detection, HandWorkedFixtureAtIou05) {
    const auto s = evaluateDetections(parse(kHandGt, MotKind::GroundTruth), parse(kHandTracks, MotKind::Results), 3, 0.5);
    EXPECT_EQ(s.tp, 3);  // B in frame 2 (IoU 1/3) no longer matches
    EXPECT_EQ(s.fp, 3);
    EXPECT_EQ(s.fn, 2);
    EXPECT_DOUBLE_EQ(s.dr, 3.0 / 5.0);
    EXPECT_DOUBLE_EQ(s.far, 3.0 / 6.0);
    EXPECT_DOUBLE_EQ(s.mota, 1.0 - (2.0 + 3.0 + 1.0) / 5.0);
}

// 8 frames, 3 objects, 5 track ids with two identity swaps, misses, false
// alarms and a box that matches only at the lower threshold.
const char* const kMmGt =
    "1,1,10,10,20,20,1,1,1\n1,2,60,10,20,20,1,1,1\n1,3,110,50,10,10,1,1,1\n"
    "2,1,12,10,20,20,1,1,1\n2,2,62,11,20,20,1,1,1\n2,3,111,50,10,10,1,1,1\n"
    "3,1,14,10,20,20,1,1,1\n3,2,64,12,20,20,1,1,1\n3,3,112,50,10,10,1,1,1\n"
    "4,1,16,10,20,20,1,1,1\n4,2,66,13,20,20,1,1,1\n"
    "5,1,18,10,20,20,1,1,1\n5,2,68,14,20,20,1,1,1\n"
    "6,1,20,10,20,20,1,1,1\n6,2,70,15,20,20,1,1,1\n6,3,115,52,10,10,1,1,1\n"
    "7,1,22,10,20,20,1,1,1\n7,2,72,16,20,20,1,1,1\n7,3,116,52,10,10,1,1,1\n"
    "8,1,24,10,20,20,1,1,1\n8,2,74,17,20,20,1,1,1\n8,3,117,52,10,10,1,1,1\n";
const char* const kMmTracks =
    "1,10,11,11,20,20,1,-1,-1,-1\n1,11,61,12,18,18,1,-1,-1,-1\n"
    "2,10,13,9,20,20,1,-1,-1,-1\n2,11,63,13,20,20,1,-1,-1,-1\n2,12,111,51,9,10,1,-1,-1,-1\n"
    "3,10,15,12,20,20,1,-1,-1,-1\n3,11,64,12,21,21,1,-1,-1,-1\n3,12,113,51,10,10,1,-1,-1,-1\n"
    "3,13,150,80,10,10,1,-1,-1,-1\n"
    "4,11,17,11,20,20,1,-1,-1,-1\n4,10,67,14,20,20,1,-1,-1,-1\n"
    "5,11,19,10,20,20,1,-1,-1,-1\n5,10,69,15,19,19,1,-1,-1,-1\n5,13,152,80,10,10,1,-1,-1,-1\n"
    "6,11,21,10,20,20,1,-1,-1,-1\n6,12,115,53,10,10,1,-1,-1,-1\n6,14,71,24,20,20,1,-1,-1,-1\n"
    "7,11,23,11,20,20,1,-1,-1,-1\n7,10,73,17,20,20,1,-1,-1,-1\n7,12,118,52,10,10,1,-1,-1,-1\n"
    "8,11,25,10,20,20,1,-1,-1,-1\n8,10,75,18,20,20,1,-1,-1,-1\n8,12,119,54,10,10,1,-1,-1,-1\n"
    "8,13,30,60,10,10,1,-1,-1,-1\n";

// py-motmetrics 1.4.0: MOTAccumulator.update per frame with
// distances.iou_matrix(gt, hyp, max_iou = 1 - tau); metrics.create().compute.
TEST(Detection, AgreesWithPyMotmetrics) {
    const auto gt = parse(kMmGt, MotKind::GroundTruth), tr = parse(kMmTracks, MotKind::Results);
    struct Ref {
        double tau;
        int matches, switches, fp, misses, idtp, idfp, idfn;
        double mota, motp_dist, idf1, idp, idr;
    };
    const Ref refs[] = {
        {0.5, 17, 2, 5, 3, 13, 11, 9, 0.5454545454545454, 0.18462267204651073, 0.5652173913043478,
         0.5416666666666666, 0.5909090909090909},
        {0.2, 17, 4, 3, 1, 14, 10, 8, 0.6363636363636364, 0.22302879198706355, 0.6086956521739131,
         0.5833333333333334, 0.6363636363636364},
    };
    for (const Ref& r : refs) {
        const auto s = evaluateDetections(gt, tr, 8, r.tau);
        SCOPED_TRACE("tau " + std::to_string(r.tau));
        EXPECT_EQ(s.gt_boxes, 22);    // num_objects
        EXPECT_EQ(s.detections, 24);  // num_predictions
        EXPECT_EQ(s.matches, r.matches);
        EXPECT_EQ(s.switches, r.switches);
        EXPECT_EQ(s.mot_fp, r.fp);
        EXPECT_EQ(s.mot_fn, r.misses);
        EXPECT_NEAR(s.mota, r.mota, 1e-12);
        EXPECT_NEAR(s.motp, 1.0 - r.motp_dist, 1e-12);  // py-motmetrics reports 1 - IoU
        EXPECT_EQ(s.idtp, r.idtp);
        EXPECT_EQ(s.idfp, r.idfp);
        EXPECT_EQ(s.idfn, r.idfn);
        EXPECT_NEAR(s.idf1, r.idf1, 1e-12);
        EXPECT_NEAR(s.idp, r.idp, 1e-12);
        EXPECT_NEAR(s.idr, r.idr, 1e-12);
    }
}

TEST(Detection, RejectsDuplicateIdsAndFramesBeyondTheClip) {
    const auto gt = parse("1,1,0,0,5,5,1,3,1\n1,1,9,9,5,5,1,3,1\n", MotKind::GroundTruth);
    EXPECT_THROW(evaluateDetections(gt, {}, 3, 0.2), std::invalid_argument);
    const auto late = parse("5,1,0,0,5,5,1,-1,-1,-1\n", MotKind::Results);
    try {
        evaluateDetections({}, late, 3, 0.2);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("frame 5 is outside"), std::string::npos) << e.what();
    }
}

// Where the misses are: recall per object, by class, size and speed over the
// ground. A person (4 x 4 px, class 1) walking 0.3 px/frame over the ground is
// found in frames 1-5 of 10; a vehicle (20 x 10 px, class 3) driving 3
// px/frame is found in every frame. The camera pans 2 px/frame (frame k sees
// the world shifted by -2 (k - 1)), which the speeds must not include.
TEST(Detection, RecallByClassSizeAndSpeedOverTheGround) {
    std::vector<MotRow> gt, tracks;
    std::vector<Mat3> world_to_frame;
    for (int f = 1; f <= 10; ++f) {
        const double pan = -2.0 * (f - 1);
        world_to_frame.push_back(translation(pan, 0.0));
        MotRow p;
        p.frame = f, p.id = 1, p.cls = 1, p.conf = 1;
        p.box = cv::Rect2d(100 + 0.3 * f + pan, 50, 4, 4);
        MotRow v = p;
        v.id = 2, v.cls = 3;
        v.box = cv::Rect2d(200 + 3.0 * f + pan, 80, 20, 10);
        gt.push_back(p), gt.push_back(v);
        MotRow t = v;
        t.id = 7, t.conf = 1;
        tracks.push_back(t);
        if (f <= 5) {
            t = p;
            t.id = 8;
            tracks.push_back(t);
        }
    }
    DetectionSummary s = evaluateDetections(gt, tracks, 10, 0.2);
    ASSERT_EQ(s.objects.size(), 2u);
    EXPECT_EQ(s.objects[0].boxes, 10);
    EXPECT_EQ(s.objects[0].matched, 5);
    EXPECT_EQ(s.objects[1].matched, 10);
    EXPECT_DOUBLE_EQ(s.objects[1].mean_w, 20.0);
    EXPECT_TRUE(recallBySpeed(s).empty());  // no path: no speeds
    setGroundSpeeds(s, gt, world_to_frame);
    EXPECT_NEAR(s.objects[0].speed, 0.3, 1e-9);
    EXPECT_NEAR(s.objects[1].speed, 3.0, 1e-9);
    const auto cls = recallByClass(s), size = recallBySize(s), speed = recallBySpeed(s);
    ASSERT_EQ(cls.size(), 2u);
    EXPECT_EQ(cls[0].name, "person");
    EXPECT_DOUBLE_EQ(cls[0].dr, 0.5);
    EXPECT_EQ(cls[1].name, "vehicle");
    EXPECT_DOUBLE_EQ(cls[1].dr, 1.0);
    ASSERT_EQ(size.size(), 2u);
    EXPECT_EQ(size[0].name, "< 8 px");
    EXPECT_EQ(size[1].name, "16-32 px");
    EXPECT_EQ(size[1].boxes, 10);
    ASSERT_EQ(speed.size(), 2u);
    EXPECT_EQ(speed[0].name, "< 0.5 px/frame");
    EXPECT_DOUBLE_EQ(speed[0].dr, 0.5);
    EXPECT_EQ(speed[1].name, ">= 2 px/frame");
    EXPECT_EQ(speed[1].objects, 1);
}
