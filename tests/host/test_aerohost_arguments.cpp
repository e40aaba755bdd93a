// test_aerohost_arguments.cpp — aerohost's argument parsing (host/src/arguments.cpp,
// library aerohost_arguments) called directly: what each option sets, and the
// usage errors (Failure with code 2) for what it does not accept. The binary's
// own tests (test_aerohost.cpp) see the same through exit codes and messages.
#include <gtest/gtest.h>

#include "arguments.hpp"
#include "failure.hpp"

#include <string>
#include <vector>

namespace {

using aerohost::Failure;
using aerohost::Options;

Options parse(std::vector<std::string> args) {
    args.insert(args.begin(), "aerohost");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    return aerohost::parse_args(int(args.size()), argv.data());
}

// The usage error's message; "" (and a test failure) when parsing succeeded.
std::string usage_error(const std::vector<std::string>& args) {
    try {
        parse(args);
    } catch (const Failure& f) {
        EXPECT_EQ(f.code, 2) << f.message;
        return f.message;
    }
    ADD_FAILURE() << "no usage error";
    return "";
}

TEST(AerohostArguments, DefaultsAndEveryOption) {
    const Options d = parse({"in.mp4"});
    EXPECT_EQ(d.input, "in.mp4");
    EXPECT_EQ(d.pass, 0);
    EXPECT_EQ(d.crf, 18);
    EXPECT_EQ(d.preset, "medium");
    EXPECT_FALSE(d.quiet || d.stats || d.packed || d.draw_tracks || d.tracks_stabilized || d.list_params || d.help);

    const Options o = parse({"-f", "p.so", "-o", "out.mkv", "--log=l.log", "-p", "smoothing=30", "--param=zoom=1",
                             "--pass", "2", "--crf=0", "--preset", "veryslow", "--tracks", "t.txt", "--tracks-coords",
                             "stabilized", "--draw-tracks", "--stats", "--packed", "-q", "in.mp4"});
    EXPECT_EQ(o.plugin, "p.so");
    EXPECT_EQ(o.output, "out.mkv");
    EXPECT_EQ(o.log, "l.log");
    ASSERT_EQ(o.params.size(), 2u);
    EXPECT_EQ(o.params[0], std::make_pair(std::string("smoothing"), std::string("30")));
    EXPECT_EQ(o.params[1], std::make_pair(std::string("zoom"), std::string("1")));
    EXPECT_EQ(o.pass, 2);
    EXPECT_EQ(o.crf, 0);
    EXPECT_EQ(o.preset, "veryslow");
    EXPECT_EQ(o.tracks, "t.txt");
    EXPECT_TRUE(o.tracks_stabilized && o.draw_tracks && o.stats && o.packed && o.quiet);
    EXPECT_EQ(o.input, "in.mp4");
}

TEST(AerohostArguments, PassSpellingsAndInputsAfterDoubleDash) {
    EXPECT_EQ(parse({"--pass", "1"}).pass, 1);
    EXPECT_EQ(parse({"--pass", "both"}).pass, 0);
    EXPECT_EQ(parse({"--pass", "1,2"}).pass, 0);
    EXPECT_EQ(parse({"--", "-odd-name.mp4"}).input, "-odd-name.mp4");
    EXPECT_EQ(parse({"-"}).input, "-");
    EXPECT_TRUE(parse({"--list-params", "-h"}).help);
}

TEST(AerohostArguments, ListParamsTakesAnOptionalAll) {
    EXPECT_TRUE(parse({"--list-params"}).list_params);
    EXPECT_FALSE(parse({"--list-params"}).list_all);
    EXPECT_TRUE(parse({"--list-params", "all"}).list_all);
    EXPECT_TRUE(parse({"--list-params=all"}).list_all);
    const Options o = parse({"--list-params", "in.mp4"});  // not "all": the input
    EXPECT_FALSE(o.list_all);
    EXPECT_EQ(o.input, "in.mp4");
    EXPECT_EQ(usage_error({"--list-params=some"}), "--list-params takes nothing or 'all', got 'some'");
}

TEST(AerohostArguments, UsageErrors) {
    EXPECT_EQ(usage_error({"a.mp4", "b.mp4"}), "more than one input given ('a.mp4' and 'b.mp4')");
    EXPECT_EQ(usage_error({"--frobnicate=1"}), "unknown option '--frobnicate'");
    EXPECT_EQ(usage_error({"-o"}), "-o needs an output file");
    EXPECT_EQ(usage_error({"--stats=0"}), "--stats takes no value, got '--stats=0'");
    EXPECT_EQ(usage_error({"-p", "=1"}), "-p needs name=value, got '=1'");
    EXPECT_EQ(usage_error({"--crf", "52"}), "--crf must be an integer 0..51, got '52'");
    EXPECT_EQ(usage_error({"--crf="}), "--crf must be an integer 0..51, got ''");
    EXPECT_EQ(usage_error({"--pass", "3"}), "--pass must be 1, 2 or both, got '3'");
    EXPECT_EQ(usage_error({"--tracks", ""}), "--tracks needs a file name");
    EXPECT_EQ(usage_error({"--tracks-coords", "world"}), "--tracks-coords must be input or stabilized, got 'world'");
    EXPECT_NE(usage_error({"--preset", "quick"}).find("unknown --preset 'quick'"), std::string::npos);
}

}  // namespace
