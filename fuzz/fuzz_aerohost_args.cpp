// fuzz_aerohost_args — aerohost's command line (host/src/arguments.cpp
// parse_args: "-p name=value", "--name=value", --crf, --pass, ...), then each
// parsed name=value through the plugin's parameter registry (set_param), as aerohost hands them on.
// Links aerohost's argument-parsing part (library aerohost_arguments) alone.
// Input: the arguments, separated by NUL bytes.
// Contract: parse_args returns options or throws Failure with code 2 (a usage
// error with a message); nothing else escapes. Accepted options are in range.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "failure.hpp"
#include "fuzz_util.hpp"
#include "param_registry.hpp"

using aerohost::Failure;
using aerohost::Options;
using aerohost::parse_args;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args{"aerohost"};
    std::string cur;
    for (size_t i = 0; i < size && args.size() < 64; ++i) {
        if (data[i] == 0) {
            args.push_back(cur);
            cur.clear();
        } else {
            cur += static_cast<char>(data[i]);
        }
    }
    if (args.size() < 64) args.push_back(cur);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    Options o;
    try {
        o = parse_args(static_cast<int>(args.size()), argv.data());
    } catch (const Failure& f) {
        if (f.code != 2 || f.message.empty()) fuzz::finding("parse_args threw a Failure that is not a usage error");
        return 0;
    } catch (const std::exception& e) {
        fuzz::unexpected("parse_args", e);
    }
    if (o.pass < 0 || o.pass > 2) fuzz::finding("parse_args accepted a bad --pass");
    if (o.crf < 0 || o.crf > 51) fuzz::finding("parse_args accepted a bad --crf");
    aerostab::plugin::Settings settings;
    for (const auto& [name, value] : o.params) {
        if (name.empty()) fuzz::finding("parse_args accepted -p with an empty name");
        try {
            (void)aerostab::plugin::set_param(settings, name, value);
        } catch (const std::exception& e) {
            fuzz::unexpected("set_param", e);
        }
    }
    return 0;
}
