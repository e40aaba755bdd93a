// failure.hpp — how every part of aerohost reports a failure: it throws a
// Failure (message without the "aerohost: " prefix, exit status), and main()
// prints it. Exit status: 1 runtime failure, 2 usage or parameter error,
// 128+signal when interrupted.
#pragma once

#include <string>

namespace aerohost {

struct Failure {
    int code;
    std::string message;
};

[[noreturn]] inline void usage_error(const std::string& m) { throw Failure{2, m}; }
[[noreturn]] inline void runtime_error(const std::string& m) { throw Failure{1, m}; }

}  // namespace aerohost
