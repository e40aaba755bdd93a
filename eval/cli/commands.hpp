// commands.hpp — aeroeval's subcommands. Each returns the process exit code:
// 0 success, 1 bad input (missing/undecodable file), 2 usage error, 3 the
// still does not register with the video.
#pragma once

#include <string>
#include <vector>

namespace aeroeval::cli {

int runSynth(const std::vector<std::string>& args);
// aeroeval synth --scene forward|orbit|low-hover (cmd_synth3d.cpp).
int runSynth3D(const std::vector<std::string>& args);
int runShake(const std::vector<std::string>& args);
int runMetrics(const std::vector<std::string>& args);
int runCompare(const std::vector<std::string>& args);
int runVideostab(const std::vector<std::string>& args);
int runPlotPath(const std::vector<std::string>& args);

extern const char* const kSynthUsage;
extern const char* const kShakeUsage;
extern const char* const kMetricsUsage;
extern const char* const kCompareUsage;
extern const char* const kVideostabUsage;
extern const char* const kPlotPathUsage;

}  // namespace aeroeval::cli
