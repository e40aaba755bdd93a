// aeroeval — evaluation tools for aerostab (and any other stabilizer).
//   aeroeval synth ...   make a synthetic shaky aerial clip with ground truth
//   aeroeval shake ...   residual shake of a video (against a still, or frame-to-frame)
//   aeroeval metrics ... ITF/PSNR, Liu et al. measures, residual shake, detection scores
//   aeroeval compare ... stabilizers x clips: the paper's tables and Fig. 12
//   aeroeval videostab . OpenCV's TwoPassStabilizer, the library baseline
//   aeroeval plot-path . a stabilizer's camera path log as a PNG (gnuplot)
#include "args.hpp"
#include "commands.hpp"
#include "video_io.hpp"

#include "aerostab_media/media.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

struct Command {
    const char* name;
    int (*run)(const std::vector<std::string>&);
    const char* const* usage;
    const char* summary;
};

const Command kCommands[] = {
    {"synth", aeroeval::cli::runSynth, &aeroeval::cli::kSynthUsage,
     "render a synthetic shaky aerial clip from a still, with its true path"},
    {"shake", aeroeval::cli::runShake, &aeroeval::cli::kShakeUsage,
     "residual shake of a video: against the world still, or frame-to-frame"},
    {"metrics", aeroeval::cli::runMetrics, &aeroeval::cli::kMetricsUsage,
     "PSNR/ITF, Liu et al. cropping/distortion/stability, residual shake, detection scores"},
    {"compare", aeroeval::cli::runCompare, &aeroeval::cli::kCompareUsage,
     "run stabilizers on clips and print the paper's tables (Markdown + CSV) and Fig. 12"},
    {"videostab", aeroeval::cli::runVideostab, &aeroeval::cli::kVideostabUsage,
     "the OpenCV videostab baseline (TwoPassStabilizer) on a video"},
    {"plot-path", aeroeval::cli::runPlotPath, &aeroeval::cli::kPlotPathUsage,
     "draw a stabilizer's camera path log (measured, smoothed, crop limits) as a PNG"},
};

void printHelp(FILE* out) {
    std::fprintf(out, "usage: aeroeval COMMAND [options]\n\ncommands:\n");
    for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    std::fprintf(out,
                 "\n'aeroeval COMMAND --help' shows a command's options.\n"
                 "exit codes: 0 ok, 1 bad input file, 2 usage error, 3 still does not register\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        printHelp(stderr);
        return 2;
    }
    // Problems reach the user as our own messages (media::Error, reader warnings).
    media::set_log_level(media::LogLevel::Quiet);
    const std::string cmd = argv[1];
    if (cmd == "-h" || cmd == "--help" || cmd == "help") {
        printHelp(stdout);
        return 0;
    }
    for (const Command& c : kCommands) {
        if (cmd != c.name) continue;
        std::vector<std::string> args(argv + 2, argv + argc);
        for (const std::string& a : args)
            if (a == "-h" || a == "--help") {
                std::fputs(*c.usage, stdout);
                return 0;
            }
        try {
            return c.run(args);
        } catch (const aeroeval::cli::UsageError& e) {
            std::fprintf(stderr, "aeroeval %s: %s\n\n%s", c.name, e.what(), *c.usage);
            return 2;
        } catch (const aeroeval::cli::InputError& e) {
            std::fprintf(stderr, "aeroeval %s: error: %s\n", c.name, e.what());
            return 1;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "aeroeval %s: error: %s\n", c.name, e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "aeroeval: unknown command '%s'\n\n", cmd.c_str());
    printHelp(stderr);
    return 2;
}
