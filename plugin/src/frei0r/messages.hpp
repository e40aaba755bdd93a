// messages.hpp — the frei0r filter's only channel to the user: frei0r has no
// error reporting, so lines on stderr, each distinct one once per process
// (MLT runs several instances; hosts call update for every frame).
#pragma once

#include <cstdio>
#include <mutex>
#include <string>

namespace aerostab::frei0r {

// Prints "aerostab (frei0r): <message>" unless `key` was reported before ("" = always).
void report(const std::string& key, const std::string& message);

// AEROSTAB_FREI0R_TRACE=1 prints every host call (to check what a host does).
bool tracing();
std::mutex& message_mutex();

}  // namespace aerostab::frei0r

#define F0R_TRACE(...)                                                                      \
    do {                                                                                    \
        if (aerostab::frei0r::tracing()) {                                                  \
            std::lock_guard<std::mutex> trace_lock(aerostab::frei0r::message_mutex());      \
            std::fprintf(stderr, "aerostab (frei0r) trace: " __VA_ARGS__);                  \
            std::fputc('\n', stderr);                                                       \
        }                                                                                   \
    } while (0)
