// fuzz_util.hpp — shared by the libFuzzer targets in fuzz/: a broken parser
// contract is reported like a crash, so libFuzzer keeps the reproducer.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace fuzz {

[[noreturn]] inline void finding(const std::string& what) {
    std::fprintf(stderr, "FUZZ CONTRACT VIOLATION: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

// An exception the parser does not document (std::out_of_range from stoi,
// std::length_error, ...): a finding, with its type and message.
[[noreturn]] inline void unexpected(const char* parser, const std::exception& e) {
    finding(std::string(parser) + " threw an undocumented exception: " + e.what());
}

}  // namespace fuzz
