// detection.hpp — detection and tracking scores against MOTChallenge ground truth.
//
// Boxes are (left, top, width, height) in any consistent pixel coordinates;
// IoU is the continuous box IoU (py-motmetrics' boxiou; core's
// aerostab::box_iou computes it for the tracker and here). A pair may match iff
// 1 - IoU <= 1 - tau (tau = the IoU threshold, 0.2 by default for objects of a
// few pixels; 0.5 is the usual figure for large ones).
//
// Ground truth rows with consider = 0 are "ignore" boxes: first the
// considered boxes are matched with the detections (one-to-one, Hungarian:
// core's aerostab::solve_assignment, minimum total 1 - IoU); then detections left unmatched that match an
// ignore box (again one-to-one at tau) are dropped from every count: missing
// an ignore box is no miss, reporting it is no false alarm.
//
// Paper (per frame, summed over frames before the ratios):
//   TP = matched pairs, FN = #GT - TP, FP = #detections - TP
//   DR  = TP / (TP + FN)               detection rate (recall), eq. 21
//   FAR = FP / (TP + FP)               false-alarm rate (1 - precision), eq. 22
//   also FP per frame (what some papers mean by a false-alarm rate).
// CLEAR-MOT (Bernardin & Stiefelhagen 2008, exactly as py-motmetrics 1.4.0's
// MOTAccumulator): per frame, first keep each object's last matched track if
// that track is present and still matches; the rest by Hungarian; a match of
// an object to a different track than its last one is an ID switch.
//   MOTA = 1 - (FN + FP + IDSW) / #GT
//   MOTP = mean IoU over matches and switches (py-motmetrics prints 1 - this)
// Identity (Ristani et al. 2016): one global one-to-one assignment of object
// ids to track ids maximising IDTP (frames in which the pair matches at tau);
//   IDF1 = 2 IDTP / (#GT boxes + #track boxes), IDP = IDTP / #track boxes,
//   IDR = IDTP / #GT boxes.
#pragma once

#include "aeroeval/camera.hpp"
#include "aeroeval/mot.hpp"

#include <limits>
#include <string>
#include <vector>

namespace aeroeval {

struct FrameDetection {
    int frame = 0;  // 1-based
    int gt = 0, detections = 0, tp = 0, fp = 0, fn = 0;
    int ignored = 0;  // detections dropped because they match an ignore box
};

// One ground-truth object's share of its considered boxes that were matched
// (the paper's one-to-one matching), and what it looked like: the class of
// its first considered box, the mean box size, and (setGroundSpeeds) its
// median speed over the ground in frame px per frame (NaN: unknown).
struct ObjectRecall {
    int id = -1, cls = -1;
    int boxes = 0, matched = 0;
    double mean_w = 0, mean_h = 0;
    double speed = std::numeric_limits<double>::quiet_NaN();
};

// The recall of a group of objects: boxes matched over boxes, as DR.
struct RecallBin {
    std::string name;
    int objects = 0, boxes = 0, matched = 0;
    double dr = 0;
};

struct DetectionSummary {
    double iou = 0.2;
    int frames = 0;
    int gt_objects = 0;  // distinct ids among the considered boxes
    int gt_boxes = 0;    // considered boxes over all frames
    int detections = 0;  // track boxes over all frames, ignored ones excluded
    int ignored = 0;
    int tp = 0, fp = 0, fn = 0;
    double dr = 0, far = 0, fp_per_frame = 0;
    // CLEAR-MOT
    int matches = 0, switches = 0, mot_fp = 0, mot_fn = 0;
    double mota = 0, motp = 0;
    // Identity
    int idtp = 0, idfp = 0, idfn = 0;
    double idf1 = 0, idp = 0, idr = 0;
    std::vector<FrameDetection> per_frame;
    std::vector<ObjectRecall> objects;  // by id
};

// `frames`: the sequence length (frames 1..frames are scored; rows beyond it
// are an error). Throws std::invalid_argument for an id that appears twice
// in one frame of either file, or rows beyond `frames`.
DetectionSummary evaluateDetections(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks, int frames,
                                    double iou_threshold);

// Each object's median speed over the ground (the world of `world_to_frame`,
// frame k at index k - 1: a synth path's truth): the centre of its box in
// frame k + 1, carried back into frame k through the world, minus its
// centre in frame k; consecutive considered boxes only.
void setGroundSpeeds(DetectionSummary& s, const std::vector<MotRow>& gt, const std::vector<Mat3>& world_to_frame);

// Where the misses are: recall by class (person, vehicle, other), by the
// larger side of the mean box (< 8, 8-16, 16-32, >= 32 px) and, where
// speeds are known, by speed over the ground (< 0.5, 0.5-1, 1-2, >= 2 px
// per frame). Empty bins are left out.
std::vector<RecallBin> recallByClass(const DetectionSummary& s);
std::vector<RecallBin> recallBySize(const DetectionSummary& s);
std::vector<RecallBin> recallBySpeed(const DetectionSummary& s);

// False tracks (whole tracks, not boxes): a track (one id of `tracks`) is
// false when in more than half of its frames its box matches no GT box at
// IoU >= iou (any GT box of that frame, consider-0 ones included: a track on
// a stopped or half-hidden mover is no false track). A false track is "on
// structure" when in more than half of its frames at least `overlap` of its
// box area lies inside one box of `structure` (aeroeval synth
// --structure-out: buildings, trees, poles) of that frame.
struct FalseTrackSummary {
    int frames = 0;
    int tracks = 0;             // distinct track ids
    int false_tracks = 0;
    int false_on_structure = 0; // of false_tracks
    double per_100_frames = 0;  // false_tracks * 100 / frames
    double structure_per_100_frames = 0;
    std::vector<int> false_ids;
};
FalseTrackSummary countFalseTracks(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                                   const std::vector<MotRow>* structure, int frames, double iou,
                                   double overlap = 0.5);

}  // namespace aeroeval
