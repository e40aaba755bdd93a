// fuzz_path_csv — aeroeval::readPathCsv (eval/src/path_csv.cpp), the synthetic
// clip's ground-truth camera path.
// Contract: returns a record or throws std::runtime_error; both paths have
// one finite homography per frame; writePathCsv of it reads back exactly
// (the writer normalises to h22 = 1 and prints 17 digits).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "aeroeval/path_csv.hpp"
#include "fuzz_util.hpp"

using namespace aeroeval;

namespace {

bool finite(const Mat3& m) {
    for (double v : m.val)
        if (!std::isfinite(v)) return false;
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    PathRecord rec;
    try {
        std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
        rec = readPathCsv(in);
    } catch (const std::runtime_error&) {
        return 0;
    } catch (const std::exception& e) {
        fuzz::unexpected("readPathCsv", e);
    }
    if (rec.truth.size() != rec.intended.size()) fuzz::finding("readPathCsv: path lengths differ");
    bool normalisable = true;
    for (size_t k = 0; k < rec.truth.size(); ++k) {
        if (!finite(rec.truth[k]) || !finite(rec.intended[k])) fuzz::finding("readPathCsv accepted a non-finite value");
        // Dividing by a tiny h22 can overflow; such a path cannot be written back.
        normalisable = normalisable && finite(normalised(rec.truth[k])) && finite(normalised(rec.intended[k]));
    }
    if (!normalisable) return 0;
    std::stringstream s;
    writePathCsv(s, rec.truth, rec.intended);
    PathRecord back;
    try {
        back = readPathCsv(s);
    } catch (const std::exception& e) {
        fuzz::finding(std::string("readPathCsv rejects what writePathCsv wrote: ") + e.what());
    }
    if (back.truth.size() != rec.truth.size()) fuzz::finding("readPathCsv(writePathCsv(p)) has another length");
    for (size_t k = 0; k < rec.truth.size(); ++k)
        for (int i = 0; i < 9; ++i)
            if (back.truth[k].val[i] != normalised(rec.truth[k]).val[i] ||
                back.intended[k].val[i] != normalised(rec.intended[k]).val[i])
                fuzz::finding("readPathCsv(writePathCsv(p)) differs at frame " + std::to_string(k));
    return 0;
}
