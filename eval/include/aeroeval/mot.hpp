// mot.hpp — MOTChallenge text files (streams only; the CLI opens the files).
//
// Ground truth:  frame,id,left,top,width,height,consider,class,visibility
// Results:       frame,id,left,top,width,height,conf,x,y,z   (x,y,z = -1)
// frame is 1-based; left/top are 1-based pixel coordinates as in MOTChallenge
// (a box whose left edge is the left edge of pixel column 0 has left = 1; a
// cv::Rect r is written r.x + 1, r.y + 1, r.width, r.height). Metrics only use
// differences of coordinates between files, so any consistent origin works.
// Classes written by aeroeval synth (MOT17 numbering): 1 = pedestrian, 3 = car;
// its --structure-out (scenes with depth): 20 = building, 21 = tree, 22 = pole.
#pragma once

#include <opencv2/core.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace aeroeval {

struct MotRow {
    int frame = 0;       // 1-based
    int id = -1;
    cv::Rect2d box;      // left, top (file coordinates), width, height
    double conf = 1.0;   // results: confidence; ground truth: the "consider" flag (0 or 1)
    int cls = -1;        // ground truth: class (-1 if absent)
    double visibility = 1.0;
    bool consider() const { return conf != 0.0; }
};

enum class MotKind { GroundTruth, Results };

// Throws std::runtime_error naming `name` and the line on a malformed line
// (fewer than 6 fields, a field that is not a number, frame < 1, a frame, id
// or class that is not an integer in int's range, negative width/height).
// Empty lines and lines starting with '#' are skipped.
std::vector<MotRow> readMot(std::istream& in, MotKind kind, const std::string& name);

void writeMotGroundTruth(std::ostream& out, const std::vector<MotRow>& rows);
void writeMotResults(std::ostream& out, const std::vector<MotRow>& rows);

}  // namespace aeroeval
