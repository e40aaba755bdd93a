// Regression tests for what the libFuzzer targets in fuzz/ found in the
// parsers of untrusted text (scripts/fuzz.sh). One test per fix; each names
// the target that found it.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>

#include "aerostab/analysis_log.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/path_csv.hpp"

using namespace aeroeval;

namespace {

std::vector<MotRow> mot(const std::string& text, MotKind kind) {
    std::istringstream in(text);
    return readMot(in, kind, "t.txt");
}

std::string pathCsv(const std::string& row) {
    return pathCsvHeader() + "\n" + row + "\n";
}

PathRecord readPath(const std::string& text) {
    std::istringstream in(text);
    return readPathCsv(in);
}

}  // namespace

// fuzz_mot: int(3.2e38) for the id was undefined behaviour (UBSan
// float-cast-overflow); frame, id and class outside int are now errors.
TEST(FuzzRegression, MotIntegerFieldsOutsideIntAreErrors) {
    EXPECT_THROW(mot("2,321177777777777777777777777777777777777,21,151,0,1\n", MotKind::Results), std::runtime_error);
    EXPECT_THROW(mot("1e10,1,0,0,5,5\n", MotKind::Results), std::runtime_error);
    EXPECT_THROW(mot("1,-3e9,0,0,5,5\n", MotKind::GroundTruth), std::runtime_error);
    EXPECT_THROW(mot("1,1,0,0,5,5,1,1e300,1\n", MotKind::GroundTruth), std::runtime_error);
    EXPECT_THROW(mot("1,1,0,0,5,5,1,2.5,1\n", MotKind::GroundTruth), std::runtime_error);
    // Results: field 8 is x (-1 by convention), not a class; any number is fine.
    EXPECT_EQ(mot("1,1,0,0,5,5,0.5,1e300,-1,-1\n", MotKind::Results).size(), 1u);
    const auto r = mot("2147483647,-2147483648,0,0,5,5,1,-1,1\n", MotKind::GroundTruth);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].frame, 2147483647);
    EXPECT_EQ(r[0].id, -2147483648);
    EXPECT_EQ(r[0].cls, -1);
}

// fuzz_mot: the writer's 64-byte buffer cut "%.2f" of values >= 1e61, so a
// file read and written again said something else.
TEST(FuzzRegression, MotLargeCoordinatesRoundTrip) {
    const auto rows = mot("1,1,1e100,-2e200,3e70,1e300,1,3,1\n", MotKind::GroundTruth);
    std::stringstream s;
    writeMotGroundTruth(s, rows);
    const auto back = readMot(s, MotKind::GroundTruth, "round trip");
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].box, rows[0].box);
}

// fuzz_path_csv: a cell was read with strtod's partial parse, so "nan",
// "inf", "1x" and an empty cell after a trailing comma were accepted, and
// int(v[0]) of a huge frame number was undefined behaviour.
TEST(FuzzRegression, PathCsvCellsMustBeWholeFiniteNumbers) {
    const std::string ok = "0,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1";
    EXPECT_EQ(readPath(pathCsv(ok)).truth.size(), 1u);
    EXPECT_EQ(readPath(pathCsv("0 ,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0, 1\r")).truth.size(), 1u);
    for (const std::string bad : {"0,nan,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1", "0,1,0,0,0,1,0,0,0,inf,1,0,0,0,1,0,0,0,1",
                                  "0,1x,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1", "0,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1,",
                                  "0,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,,1", "1e300,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1",
                                  "0.5,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1"})
        EXPECT_THROW(readPath(pathCsv(bad)), std::runtime_error) << bad;
}

// make fuzz (fuzz_analysis_log): "param k 30\r\r\r\n" kept "30\r\r" as the value,
// which format_log wrote back and the next parse shortened by one CR.
TEST(FuzzRegression, AnalysisLogCarriageReturnsAreBlanks) {
    const std::string text =
        "aerostab-log 1\nwidth 320\nheight 240\nfps 30000/1001\nframes 0\nparam deteps 30\r\r\r\n";
    const aerostab::AnalysisLog log = aerostab::parse_log(text);
    ASSERT_EQ(log.params.size(), 1u);
    EXPECT_EQ(log.params[0].second, "30");
    const std::string again = aerostab::format_log(log);
    EXPECT_EQ(aerostab::format_log(aerostab::parse_log(again)), again);
    EXPECT_THROW(aerostab::parse_log("aerostab-log 1\nwidth 320\nheight 240\nfps 30/1\nframes 0\nparam a 3\r0\n"),
                 aerostab::LogError);  // a CR inside a value: four fields
}
