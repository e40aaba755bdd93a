// arguments.hpp — aerohost's command line: the options it takes, their
// parsing and the help text. Parsing only reads argv: no file is touched
// and nothing is loaded (the libFuzzer target fuzz_aerohost_args links this
// part alone).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace aerohost {

struct Options {
    std::string plugin;
    std::string input;
    std::string output;
    std::string log;
    std::vector<std::pair<std::string, std::string>> params;
    int pass = 0;  // 0 = both
    int crf = 18;
    std::string preset = "medium";
    bool quiet = false;
    std::string tracks;             // --tracks FILE
    bool tracks_stabilized = false; // --tracks-coords stabilized
    bool draw_tracks = false;
    std::string mask;               // --mask FILE: the validity mask of every output frame
    bool stats = false;             // --stats
    bool packed = false;            // --packed
    bool list_params = false;
    bool list_all = false;  // --list-params all: every parameter, by group
    bool help = false;
};

// The options of argv[1..argc-1]; throws Failure with code 2 (a usage error)
// for anything it does not accept. Only the syntax is checked here: whether
// the files exist and the plugin takes the parameters is checked later.
Options parse_args(int argc, char** argv);

// The text of aerohost -h.
extern const char* const kUsage;

}  // namespace aerohost
