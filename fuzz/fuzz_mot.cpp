// fuzz_mot — aeroeval::readMot (eval/src/mot.cpp), MOTChallenge ground truth
// and results files; each input is read as both kinds.
// Contract: returns rows or throws std::runtime_error; rows have frame >= 1,
// integer fields and non-negative sizes; writing the rows and reading them
// back gives the same rows (to the writer's two decimals).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "aeroeval/mot.hpp"
#include "fuzz_util.hpp"

using namespace aeroeval;

namespace {

// The writer prints two decimals; the value read back may differ by half a unit.
bool close(double a, double b) { return std::fabs(a - b) <= 0.005 + 1e-12 * std::fabs(a); }

void check(const std::string& text, MotKind kind) {
    std::vector<MotRow> rows;
    try {
        std::istringstream in(text);
        rows = readMot(in, kind, "fuzz");
    } catch (const std::runtime_error&) {
        return;
    } catch (const std::exception& e) {
        fuzz::unexpected("readMot", e);
    }
    for (const MotRow& r : rows)
        if (r.frame < 1 || !(r.box.width >= 0) || !(r.box.height >= 0)) fuzz::finding("readMot accepted a bad row");
    std::stringstream s;
    if (kind == MotKind::GroundTruth) writeMotGroundTruth(s, rows);
    else writeMotResults(s, rows);
    std::vector<MotRow> back;
    try {
        back = readMot(s, kind, "round trip");
    } catch (const std::exception& e) {
        fuzz::finding(std::string("readMot rejects what writeMot wrote: ") + e.what());
    }
    if (back.size() != rows.size()) fuzz::finding("readMot(writeMot(rows)) has another row count");
    for (size_t i = 0; i < rows.size(); ++i) {
        const MotRow &a = rows[i], &b = back[i];
        bool ok = a.frame == b.frame && a.id == b.id && close(a.box.x, b.box.x) && close(a.box.y, b.box.y) &&
                  close(a.box.width, b.box.width) && close(a.box.height, b.box.height) && close(a.conf, b.conf);
        if (kind == MotKind::GroundTruth) ok = ok && a.cls == b.cls && close(a.visibility, b.visibility);
        if (!ok) fuzz::finding("readMot(writeMot(rows)) differs at row " + std::to_string(i) + ":\n" + s.str());
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    check(text, MotKind::GroundTruth);
    check(text, MotKind::Results);
    return 0;
}
